"""What a learner observes and is rewarded for: EMG features, the normalized state, the reward.

The state of the learner for joint j is the thesis's ``<s_1, theta_e, dtheta_e, theta_j>``: the
differential biceps - triceps EMG (rectified and smoothed exactly as the elbow's proportional control
smooths it, by ``bento_controller.emg_mapping``), the elbow angle and velocity, and the joint's own
angle, each mapped to [0, 1] by configured ranges. The reward is ``r_j = -|theta*_j - theta_j|`` [rad].
The reactive baseline sees the target and moves toward it as fast as the velocity bound allows; it is
what a learned policy has to beat by anticipating the target from the EMG and the elbow.
"""

from __future__ import annotations

import os
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.config import ConfigError, package_config_path, value_range
from bento_controller.config import load_arm_config
from bento_controller.mapping.emg_mapping import make_filter
from bento_controller.units import ticks_to_rad

#: The order of the signals in a learner's state vector.
STATE_SIGNALS = ("emg_differential", "elbow_angle", "elbow_velocity", "joint_angle")


def arm_joint_limits(arm_config: str, joints: Sequence[str]) -> dict[str, tuple[float, float]]:
    """Each joint's [lo, hi] angle limits [rad] from a bento_controller arm configuration file.

    ``arm_config`` is a file name in bento_controller's config directory, or a path.
    """
    path = arm_config if os.path.isfile(arm_config) else package_config_path("bento_controller", arm_config)
    arm = load_arm_config(path)
    limits = {}
    for name in joints:
        if name not in arm.names:
            raise ConfigError(f"arm configuration {path} has no joint {name!r} (it has {arm.names})")
        joint = arm.joint(name)
        ends = sorted(float(ticks_to_rad(t, joint.direction, joint.offset)) for t in (joint.min, joint.max))
        limits[name] = (ends[0], ends[1])
    return limits


class EmgFeatures:
    """Rectified, smoothed biceps and triceps EMG and their difference, from raw Trigno batches.

    The filter is the one the elbow's proportional control uses, so the learner sees the signal that
    moved the elbow. With several sensors over a muscle, the muscle's signal is their mean.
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
            raise ConfigError("emg: biceps_sensors and triceps_sensors must each name at least one sensor")
        self.sensors = self.biceps + self.triceps
        self.filter = make_filter(dict(filter_spec), len(self.sensors))

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> EmgFeatures:
        emg = config["emg"]
        return cls(emg["biceps_sensors"], emg["triceps_sensors"], emg["filter"])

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
        self.ranges = {name: value_range(r, f"normalization.{name}") for name, r in ranges.items()}

    @classmethod
    def from_config(
        cls,
        config: Mapping[str, Any],
        joint_limits: Mapping[str, tuple[float, float]],
    ) -> Normalizer:
        """Ranges for the elbow and every learned joint; ``null`` entries take the joint's limits."""
        norm = config["normalization"]
        for key in STATE_SIGNALS:
            if key not in norm:
                raise ConfigError(f"normalization is missing {key!r}")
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
    command acts (row 0 is the plant's current position). ``plant`` is a :class:`acrl_lfd.plant.JointPlant`.
    """
    targets = np.asarray(targets, dtype=np.float64)
    angles = np.empty_like(targets)
    for k in range(targets.shape[0]):
        angles[k] = plant.positions
        plant.advance(reactive_command(targets[k], angles[k], plant.period, plant.bound))
    return angles
