"""One recording cut in two at a moment: the demonstration to learn from and the stretch held out.

A held-out test session of the same day is what ``train --test`` scores a policy on; when only one
demonstration was recorded, its last seconds serve. Every message is copied unchanged (serialized, with
its receive time) into the part its receive time falls in; the recording's files are never changed.
Each part is written to a temporary name beside its target and renamed, so an interrupted split leaves no
half-written bag.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Sequence

from acrl_lfd.demonstrations.bags import BagError


@dataclass
class Split:
    cut: float  # receive time [s] where the second part begins
    seconds: tuple[float, float]  # the parts' lengths [s]
    messages: tuple[int, int]


def _times(paths: Sequence[str]) -> tuple[float, float]:
    import rosbag

    first, last = float("inf"), float("-inf")
    for path in paths:
        with rosbag.Bag(path) as bag:
            if bag.get_message_count():
                first = min(first, bag.get_start_time())
                last = max(last, bag.get_end_time())
    if first > last:
        raise BagError("{}: no messages to split".format(", ".join(paths)))
    return first, last


def split_last(paths: Sequence[str], held_out: float, first_path: str, second_path: str) -> Split:
    """Copy the recording in ``paths`` (chunks in order) into ``first_path`` (all but its last
    ``held_out`` seconds) and ``second_path`` (those seconds)."""
    import rosbag

    first, last = _times(paths)
    if not 0 < held_out < last - first:
        raise ValueError(f"cannot hold out {held_out:g} s of a {last - first:.1f} s recording")
    cut = last - held_out
    counts = [0, 0]
    partial = [first_path + ".part", second_path + ".part"]
    try:
        with rosbag.Bag(partial[0], "w", compression="lz4") as out0, \
                rosbag.Bag(partial[1], "w", compression="lz4") as out1:
            for path in paths:
                with rosbag.Bag(path) as bag:
                    for topic, raw, when in bag.read_messages(raw=True):
                        part = 0 if when.to_sec() < cut else 1
                        (out0, out1)[part].write(topic, raw, when, raw=True)
                        counts[part] += 1
        for source, target in zip(partial, (first_path, second_path)):
            os.replace(source, target)
    finally:
        for path in partial:
            if os.path.exists(path):
                os.remove(path)
    return Split(cut=cut, seconds=(cut - first, last - cut), messages=(counts[0], counts[1]))
