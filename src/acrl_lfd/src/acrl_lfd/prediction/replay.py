"""A bag's messages through the gvf node's path, as fast as they can be read.

Messages go to a :class:`SignalBoard` in the order they were recorded; the GVFs update on the fixed
period of the recording's clock, each update seeing the latest values before it, as the node's timer
does. Several bags continue one learner (a new episode starts at each bag and after a silence).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from acrl_lfd.demonstrations.bags import BagError, BagReport, _OpenBag
from acrl_lfd.prediction.horde_set import PredictionSet
from acrl_lfd.prediction.signals import SignalBoard


@dataclass
class Trace:
    """Per update: time [s from the first update], normalized predictions and cumulants (file order)."""

    time: np.ndarray
    predictions: np.ndarray
    cumulants: np.ndarray
    signals: dict = field(default_factory=dict)  # name -> raw value per update
    notes: list = field(default_factory=list)
    states: list = field(default_factory=list)  # per Horde group: (n, signals) normalized, if recorded


def feed(board: SignalBoard, topic: str, kind: str, msg: object, stamp: float) -> None:
    """One message (a genpy message, from a bag or a subscriber) onto the board."""
    if kind == "joint_state":
        board.on_joint_state(topic, stamp, msg.name, msg.position, msg.velocity)
    elif kind == "object":
        board.on_object(topic, stamp, int(msg.id))
    else:
        board.on_emg(topic, stamp, np.asarray(msg.data, dtype=np.float64)[None, :])


def replay(
    paths: Sequence[str],
    horde: PredictionSet,
    max_gap: float = 1.0,
    record_signals: Sequence[str] = (),
    record_states: bool = False,
) -> Trace:
    """Learn over ``paths`` in order; the trace holds every update (and, with ``record_states``, each
    group's normalized state signals as the tile coder saw them)."""
    spec = horde.spec
    period = spec.update_period
    kinds = spec.topics()
    times, preds, cums = [], [], []
    signals: dict = {name: [] for name in record_signals}
    notes: list = []
    states: list = [[] for _ in horde.groups] if record_states else []
    offset = 0.0
    cumulant_names = horde.cumulant_names
    for path in paths:
        report = BagReport(path=path)
        board = SignalBoard(spec)
        horde.reset()
        first, next_update, last_message = None, None, None
        count = 0
        with _OpenBag(path, report) as bag:
            try:
                for topic, msg, when in bag.read_messages(topics=list(kinds)):
                    t = when.to_sec()
                    if first is None:
                        first, next_update = t, t + period
                    if last_message is not None and t - last_message > max_gap:
                        notes.append(
                            f"{path}: {t - last_message:.1f} s without messages at {t - first:.1f} s; "
                            "a new episode starts"
                        )
                        horde.reset()
                        next_update = t + period
                    while next_update <= t:
                        if horde.update(board):
                            times.append(offset + next_update - first)
                            preds.append(horde.normalized())
                            cums.append(board.raw(cumulant_names))
                            for name in record_signals:
                                signals[name].append(board.value[name])
                            for rows, group in zip(states, horde.groups):
                                rows.append(board.normalized(group[0]))
                        next_update += period
                    feed(board, topic, kinds[topic], msg, t)
                    last_message = t
                    count += 1
            except Exception as error:  # a damaged chunk ends the readable part; what came before is kept
                notes.append(f"{path}: reading stopped early at a damaged record: {error}")
        notes.extend(report.notes)
        if count == 0:
            notes.append(f"{path}: no messages on {', '.join(sorted(kinds))}")
        if board.rejected:
            notes.append(f"{path}: {board.rejected} messages with missing or non-finite values skipped")
        if first is not None and next_update is not None:
            offset += next_update - first
    if not times:
        raise BagError(
            "no update could be made from {} (a signal never came: needs {})".format(
                ", ".join(paths), ", ".join(horde.needed())
            )
        )
    return Trace(
        np.array(times),
        np.array(preds),
        np.array(cums),
        {k: np.array(v) for k, v in signals.items()},
        notes,
        [np.array(rows) for rows in states],
    )
