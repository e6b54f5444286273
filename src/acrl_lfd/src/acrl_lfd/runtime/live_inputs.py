"""The live signals a learner on the arm sees: the latest of each stream, as the offline grid holds them.

Offline, every stream is sampled at each update time by its latest sample at or before that time, with the
EMG smoothed at its own rate first (:mod:`acrl_lfd.demonstrations.dataset`). Live, the same holds by
construction: each EMG batch is smoothed as it arrives and its last sample kept, and joint states and
targets are kept as they come. Each input remembers when it last arrived, so a silent stream is seen as
stale (the arm then gets zero velocity) rather than as its last value held forever.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from acrl_lfd.agent.features import EmgDifferential, Normalizer
from acrl_lfd.staleness import stale_inputs

#: The inputs, by the names that staleness and diagnostics report.
INPUTS = ("emg", "joint_states", "targets")
#: The processed EMG the learners see, as ``/lfd/emg_features`` names it.
EMG_FEATURES = ("biceps_mav", "triceps_mav", "biceps_minus_triceps")


class LiveInputs:
    """The latest EMG differential, elbow angle and velocity, learned joints' angles and targets.

    Args:
        emg: the EMG smoothing and sensors (those the policy was trained with).
        normalizer: the state signals' ranges.
        elbow_joint: the user's joint in ``/bento/joint_states``.
        joints: the learned joints, in the learners' order.
        elbow_velocity: ``"joint_states"`` (its velocity field) or ``"differentiate"`` (from successive
            angles); the velocity field is differentiated anyway when it is empty.
    """

    def __init__(
        self,
        emg: EmgDifferential,
        normalizer: Normalizer,
        elbow_joint: str,
        joints: Sequence[str],
        elbow_velocity: str = "joint_states",
    ) -> None:
        self.emg = emg
        self.normalizer = normalizer
        self.elbow_joint = elbow_joint
        self.joints = list(joints)
        self.velocity_source = elbow_velocity
        self.emg_differential = math.nan
        self.emg_mav = (math.nan, math.nan)  # smoothed |x| of the biceps and of the triceps sensors
        self.elbow_angle = math.nan
        self.elbow_velocity = math.nan
        self.angles = [math.nan] * len(self.joints)
        self.targets = np.full(len(self.joints), np.nan)
        self.arrived = {name: -math.inf for name in INPUTS}
        self.rejected = {name: 0 for name in INPUTS}  # messages refused (missing joints, NaN, bad shape)
        self._columns: np.ndarray | None = None
        self._column_ids: tuple = ()
        self._elbow_before: tuple[float, float] | None = None  # (time, angle) for differentiation

    # -- the streams --------------------------------------------------------------------------------------

    def on_emg(self, sensor_ids: Sequence[int], data: Sequence[float], samples: int, now: float) -> bool:
        """A batch of raw EMG (samples x channels, row-major, as ``delsys_trigno/EmgBatch`` carries it);
        False if it was refused (counted in ``rejected``)."""
        ids = tuple(int(s) for s in sensor_ids)
        values = np.asarray(data, dtype=np.float64)
        if samples < 1 or values.size != samples * len(ids):
            self.rejected["emg"] += 1
            return False
        if ids != self._column_ids:
            try:
                self._columns = self.emg.columns(ids)
            except ValueError:
                self.rejected["emg"] += 1
                return False
            self._column_ids = ids
        block = values.reshape(samples, len(ids))[:, self._columns]
        block = block[np.isfinite(block).all(axis=1)]
        if not block.shape[0]:
            self.rejected["emg"] += 1
            return False
        smoothed = self.emg.smooth(block)
        self.emg_differential = float(self.emg.differential(smoothed)[-1])
        biceps = len(self.emg.biceps)
        self.emg_mav = (float(smoothed[-1, :biceps].mean()), float(smoothed[-1, biceps:].mean()))
        self.arrived["emg"] = now
        return True

    def on_joint_states(
        self, names: Sequence[str], positions: Sequence[float], velocities: Sequence[float], now: float
    ) -> None:
        """A ``sensor_msgs/JointState`` of the arm: the elbow and the learned joints' angles."""
        index = {name: k for k, name in enumerate(names)}
        wanted = [self.elbow_joint, *self.joints]
        if any(name not in index or index[name] >= len(positions) for name in wanted):
            self.rejected["joint_states"] += 1
            return
        values = [float(positions[index[name]]) for name in wanted]
        if not all(math.isfinite(v) for v in values):
            self.rejected["joint_states"] += 1
            return
        elbow = values[0]
        k = index[self.elbow_joint]
        reported = float(velocities[k]) if k < len(velocities) else math.nan
        if self.velocity_source == "joint_states" and math.isfinite(reported):
            self.elbow_velocity = reported
        elif self._elbow_before is not None and now > self._elbow_before[0]:
            self.elbow_velocity = (elbow - self._elbow_before[1]) / (now - self._elbow_before[0])
        elif not math.isfinite(self.elbow_velocity):
            self.elbow_velocity = 0.0
        self._elbow_before = (now, elbow)
        self.elbow_angle = elbow
        self.angles = values[1:]
        self.arrived["joint_states"] = now

    def on_targets(self, names: Sequence[str], positions: Sequence[float], now: float) -> None:
        """A ``/lfd/targets`` JointState: the demonstrated angles of the learned joints."""
        index = {name: k for k, name in enumerate(names)}
        if any(name not in index or index[name] >= len(positions) for name in self.joints):
            self.rejected["targets"] += 1
            return
        values = np.array([float(positions[index[name]]) for name in self.joints])
        if not np.isfinite(values).all():
            self.rejected["targets"] += 1
            return
        self.targets = values
        self.arrived["targets"] = now

    # -- what the learners see ----------------------------------------------------------------------------

    def stale(self, now: float, stale_timeout: float, needed: Sequence[str] = INPUTS) -> list[str]:
        """The ``needed`` inputs that never arrived or have been silent for longer than ``stale_timeout``."""
        return stale_inputs(self.arrived, now, stale_timeout, needed)

    def row(self) -> np.ndarray:
        """The normalized (s_1, theta_e, dtheta_e) of the latest signals."""
        n = self.normalizer
        return np.array(
            [
                float(n("emg_differential", self.emg_differential)),
                float(n("elbow_angle", self.elbow_angle)),
                float(n("elbow_velocity", self.elbow_velocity)),
            ]
        )

    def emg_features(self) -> tuple[list, list]:
        """The latest :data:`EMG_FEATURES` [V] and the same on [0, 1]: the differential by its configured
        range, as the learners see it; each mean absolute value by [0, the differential's upper bound],
        the largest differential a muscle alone can make on that scale."""
        biceps, triceps = self.emg_mav
        values = [biceps, triceps, self.emg_differential]
        hi = self.normalizer.lo_hi("emg_differential")[1]
        normalized = [
            float(np.clip(biceps / hi, 0.0, 1.0)),
            float(np.clip(triceps / hi, 0.0, 1.0)),
            float(self.normalizer("emg_differential", self.emg_differential)),
        ]
        return values, normalized

    def snapshot(self) -> dict[str, Any]:
        """The latest raw values (for logs and diagnostics)."""
        return {
            "emg_differential": self.emg_differential,
            "elbow_angle": self.elbow_angle,
            "elbow_velocity": self.elbow_velocity,
            "angles": list(self.angles),
            "targets": self.targets.tolist(),
        }
