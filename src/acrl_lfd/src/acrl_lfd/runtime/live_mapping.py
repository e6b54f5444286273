"""The demonstration mapping as the record phase runs it live: glove and wrist IMU in, targets out.

Each calibrated glove sample, with the training wrist's latest orientation, gives the learned joints'
targets through :class:`~acrl_lfd.demonstrations.mapping.DemonstrationMapping` (the code the offline
pipeline uses on a bag without ``/lfd/targets``), published as ``/lfd/targets``. The Bento's wrist
rotation mirrors the training wrist's roll by position control here; its wrist flexion and hand are
bento_cyberglove's (the same mapping's values, in bento_teleop's bento_cyberglove.yaml). The wrist
command is clamped to the joint's limits and moves at most ``max_rate``; with a stale orientation no
target is given and the wrist is not commanded (the arm holds). Freshness is reckoned in the time the
messages arrived, so that a busy machine delaying a whole batch does not count its samples as old twice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.demonstrations.bags import quaternion_columns, sensor_ids
from acrl_lfd.demonstrations.mapping import DemonstrationMapping, quaternion_roll
from acrl_lfd.staleness import is_stale
from bento_common.validation import NAME, POSITIVE, check, section

SCHEMA = section({"stale_timeout": POSITIVE, "wrist_joint": NAME, "max_rate": POSITIVE})


@dataclass
class Targets:
    stamp: float
    names: tuple
    values: np.ndarray  # (3,) [rad]
    wrist_command: float | None  # the wrist rotation's POSITION command [rad], None: not commanded


class LiveDemonstrationMapping:
    def __init__(self, mapping: DemonstrationMapping, settings: Mapping[str, Any],
                 wrist_limits: tuple[float, float], source: str = "") -> None:
        check(dict(settings), SCHEMA, (), source or None, "demonstration mapping parameters")
        self.mapping = mapping
        self.stale_timeout = float(settings["stale_timeout"])
        self.wrist_joint = str(settings["wrist_joint"])
        self.max_rate = float(settings["max_rate"])
        self.limits = wrist_limits
        self.roll: float | None = None
        self.roll_stamp = -np.inf  # the sample's time [s]
        self.roll_received = -np.inf  # when its batch arrived [s]
        self._command: float | None = None
        self._command_stamp = 0.0
        self.skipped_imu = 0  # batches without the training wrist's orientation, or with bad values
        self.stale = 0  # glove samples without a fresh orientation
        self._columns: dict = {}

    def on_imu(self, ids: Any, names: Sequence[str], samples: int, data: Sequence[float], stamp: float,
               rate: float, received: float) -> None:
        """An AuxBatch: keep the roll of its last finite orientation sample of the training wrist."""
        key = (bytes(sensor_ids(ids)), tuple(names))
        if key not in self._columns:
            self._columns[key] = quaternion_columns(sensor_ids(ids), names, self.mapping.imu_sensor)
        cols = self._columns[key]
        values = np.asarray(data, dtype=float)
        width = len(names)
        if cols is None or samples <= 0 or values.size != samples * width:
            self.skipped_imu += 1
            return
        quats = values.reshape(samples, width)[:, cols]
        good = np.flatnonzero(np.isfinite(quats).all(axis=1) & (np.abs(quats).sum(axis=1) > 0))
        if good.size == 0:
            self.skipped_imu += 1
            return
        last = int(good[-1])
        self.roll = float(quaternion_roll(quats[last])[()])
        self.roll_stamp = stamp + last / rate if rate > 0 else stamp
        self.roll_received = received

    def fresh(self, now: float) -> bool:
        """Whether an orientation of the training wrist arrived within ``stale_timeout`` of ``now``."""
        return self.roll is not None and not is_stale(self.roll_received, now, self.stale_timeout)

    def on_glove(self, names: Sequence[str], positions: Sequence[float], stamp: float,
                 received: float) -> Targets | None:
        """A calibrated glove sample: the targets, or None (no fresh orientation; a bad sample raises)."""
        glove = np.asarray(positions, dtype=float)
        if len(names) != glove.size:
            raise ValueError(f"glove sample has {len(names)} names but {glove.size} positions")
        if not self.fresh(received):
            self.stale += 1
            return None
        cols = self.mapping.columns(names)
        used = glove[[cols["pitch"], *cols["fingers"]]]
        if not np.isfinite(used).all():
            raise ValueError("glove sample holds NaN or infinite angles")
        values = self.mapping.targets(glove[None, :], np.array([self.roll]), names)[0]
        return Targets(stamp, self.mapping.JOINTS, values, self._wrist(float(values[0]), stamp))

    def _wrist(self, target: float, stamp: float) -> float:
        lo, hi = self.limits
        goal = min(max(target, lo), hi)
        if self._command is not None:
            step = self.max_rate * max(stamp - self._command_stamp, 0.0)
            goal = min(max(goal, self._command - step), self._command + step)
        self._command, self._command_stamp = goal, stamp
        return goal
