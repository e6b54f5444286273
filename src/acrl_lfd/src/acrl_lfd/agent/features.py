"""What a learner observes and is rewarded for: EMG features, the normalized state, the reward.

The state of the learner for joint j is the thesis's ``<s_1, theta_e, dtheta_e, theta_j>``: the
differential biceps - triceps EMG, the elbow angle and velocity, and the joint's own angle, each mapped
to [0, 1] by configured ranges. The EMG is rectified and smoothed exactly as the elbow's proportional
control smooths it: the filter and the biceps/triceps sensors are read from that control's own mapping
file (``proportional_control`` in lfd.yaml, a bento_teleop ``bento_trigno.yaml``), so the learner
sees the signal that moved the elbow and the two cannot disagree. The reward is
``r_j = -|theta*_j - theta_j|`` [rad]. The reactive baseline sees the target and moves toward it as fast
as the velocity bound allows; it is what a learned policy has to beat by anticipating the target from the
EMG and the elbow.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.config import package_config_path
from bento_common.validation import ConfigError
from bento_teleop.mapping.emg_config import load_mapping
from bento_teleop.mapping.emg_mapping import make_filter

#: The order of the signals in a learner's state vector.
STATE_SIGNALS = ("emg_differential", "elbow_angle", "elbow_velocity", "joint_angle")


class EmgDifferential:
    """Rectified, smoothed biceps and triceps EMG and their difference s_BI - s_TRI, from raw Trigno batches.

    With several sensors over a muscle, the muscle's signal is their mean. Built from the proportional
    control's mapping (:meth:`from_mapping_file`), or from the settings a policy file recorded
    (:meth:`from_settings`).
    """

    def __init__(
        self,
        biceps_sensors: Sequence[int],
        triceps_sensors: Sequence[int],
        filter_spec: Mapping[str, Any],
    ) -> None:
        self.biceps = [int(s) for s in biceps_sensors]
        self.triceps = [int(s) for s in triceps_sensors]
        if not self.biceps or not self.triceps:
            raise ConfigError(["biceps and triceps must each have at least one sensor"])
        self.sensors = self.biceps + self.triceps
        self.filter_spec = dict(filter_spec)
        self.filter = make_filter(self.filter_spec, len(self.sensors))

    @classmethod
    def from_mapping_file(cls, path: str, elbow_joint: str) -> EmgDifferential:
        """The filter and the sensors of the group that drives ``elbow_joint`` in a bento_trigno mapping.

        The group's positive side is the biceps (it flexes the elbow), its negative side the triceps.
        """
        mapping = load_mapping(path).to_config()
        sensor_of = {c["name"]: int(c["sensor"]) for c in mapping["channels"]}
        groups = [g for g in mapping["groups"] if any(j["name"] == elbow_joint for j in g["joints"])]
        if len(groups) != 1:
            raise ConfigError([f"no single group drives {elbow_joint!r} (found {len(groups)})"], path,
                              "proportional-control mapping")
        group = groups[0]
        return cls(
            [sensor_of[name] for name in group["positive"]],
            [sensor_of[name] for name in group["negative"]],
            mapping["filter"],
        )

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> EmgDifferential:
        """From lfd.yaml's ``proportional_control`` file and ``elbow_joint``."""
        path = package_config_path("bento_teleop", config["proportional_control"])
        return cls.from_mapping_file(path, config["elbow_joint"])

    @classmethod
    def from_settings(cls, settings: Mapping[str, Any]) -> EmgDifferential:
        """From :meth:`settings` (what a policy file records)."""
        return cls(settings["biceps_sensors"], settings["triceps_sensors"], settings["filter"])

    def settings(self) -> dict[str, Any]:
        """The sensors and the filter, JSON-compatible."""
        return {"biceps_sensors": list(self.biceps), "triceps_sensors": list(self.triceps),
                "filter": dict(self.filter_spec)}

    def columns(self, sensor_ids: Sequence[int]) -> np.ndarray:
        """The batch columns of the biceps then triceps sensors."""
        ids = [int(s) for s in sensor_ids]
        missing = [s for s in self.sensors if s not in ids]
        if missing:
            raise ValueError(f"EMG stream has no column for sensors {missing} (it has {ids})")
        return np.array([ids.index(s) for s in self.sensors], dtype=np.int64)

    def smooth(self, samples: np.ndarray) -> np.ndarray:
        """Smoothed |x| of each (biceps..., triceps...) column of ``samples``, continuing the stream."""
        return self.filter.filter(samples)

    def differential(self, smoothed: np.ndarray) -> np.ndarray:
        """The differential pair s_BI - s_TRI of smoothed (samples x sensors) EMG."""
        smoothed = np.asarray(smoothed, dtype=np.float64)
        nb = len(self.biceps)
        return smoothed[:, :nb].mean(axis=1) - smoothed[:, nb:].mean(axis=1)


class Normalizer:
    """Maps each state signal linearly from its configured [lo, hi] onto [0, 1], clamped.

    Clamping keeps an unusually strong contraction on another day inside the tile coder's grid rather
    than off it.
    """

    def __init__(self, ranges: Mapping[str, Sequence[float]]) -> None:
        self.ranges = {name: (float(r[0]), float(r[1])) for name, r in ranges.items()}
        for name, (lo, hi) in self.ranges.items():
            if not hi > lo:
                raise ConfigError([f"normalization.{name}: hi ({hi!r}) must be greater than lo ({lo!r})"])

    @classmethod
    def from_config(
        cls,
        config: Mapping[str, Any],
        joint_limits: Mapping[str, tuple[float, float]],
    ) -> Normalizer:
        """Ranges for the elbow and every learned joint; ``null`` entries take the joint's limits."""
        norm = config["normalization"]
        ranges: dict[str, Sequence[float]] = {
            "emg_differential": norm["emg_differential"],
            "elbow_velocity": norm["elbow_velocity"],
        }
        elbow = config["elbow_joint"]
        ranges["elbow_angle"] = (
            norm["elbow_angle"] if norm["elbow_angle"] is not None else joint_limits[elbow]
        )
        for joint in config["learned_joints"]:
            ranges[joint] = norm["joint_angle"] if norm["joint_angle"] is not None else joint_limits[joint]
        return cls(ranges)

    def lo_hi(self, name: str) -> tuple[float, float]:
        lo, hi = self.ranges[name]
        return lo, hi

    def __call__(self, name: str, values: np.ndarray) -> np.ndarray:
        lo, hi = self.ranges[name]
        return np.clip((np.asarray(values, dtype=np.float64) - lo) / (hi - lo), 0.0, 1.0)

    def to_dict(self) -> dict[str, list]:
        return {name: [float(lo), float(hi)] for name, (lo, hi) in self.ranges.items()}


def reward(target: Any, angle: Any, out: np.ndarray | None = None) -> np.ndarray:
    """The thesis's reward r_j = -|theta*_j - theta_j| [rad] (into ``out``: the training loop's buffer)."""
    out = np.subtract(target, angle, out=out)
    np.abs(out, out=out)
    return np.negative(out, out=out)


def reactive_command(target: np.ndarray, angle: np.ndarray, period: float, bound: float) -> np.ndarray:
    """The reactive baseline's velocity: toward the target as fast as the bound allows, no overshoot."""
    return np.clip((np.asarray(target) - np.asarray(angle)) / period, -bound, bound)


def reactive_trajectory(targets: np.ndarray, plant: Any) -> np.ndarray:
    """Joint angles of the reactive baseline driving ``plant`` over a sequence of update steps.

    ``targets`` is (steps x joints); row k of the result is the angle at step k, before the step's
    command acts (row 0 is the plant's current position). ``plant`` is an
    :class:`acrl_lfd.training.plant.JointPlant`.
    """
    targets = np.asarray(targets, dtype=np.float64)
    angles = np.empty_like(targets)
    for k in range(targets.shape[0]):
        angles[k] = plant.positions
        plant.advance(reactive_command(targets[k], angles[k], plant.period, plant.bound))
    return angles
