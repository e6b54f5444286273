"""Demonstration bags aligned in time onto the learning-update grid.

Every stream is sampled at each update time by its latest sample at or before that time (zero-order
hold), which is what an online learner subscribed to the topics would have seen. EMG is smoothed at its
own 2 kHz rate first. Grid steps where a stream had been silent for longer than ``max_gap`` are dropped
and reported; several bags are concatenated in the order given, and the split chunks of one recording
(``NAME_0.bag``, ``NAME_1.bag``, ...) are aligned as one bag.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.agent.features import EmgDifferential
from acrl_lfd.demonstrations.bags import BagError, Streams, merge_streams, read_streams, recordings
from acrl_lfd.demonstrations.mapping import DemonstrationMapping, quaternion_roll


@dataclass
class Dataset:
    """Aligned demonstration data, one row per learning update."""

    period: float
    joints: list[str]
    time: np.ndarray  # (n,) seconds since the start of the first bag
    emg_differential: np.ndarray  # (n,) s_BI - s_TRI [V]
    elbow_angle: np.ndarray  # (n,) [rad]
    elbow_velocity: np.ndarray  # (n,) [rad/s]
    targets: np.ndarray  # (n, joints) theta* [rad]
    emg: dict[str, Any] = field(default_factory=dict)  # EmgDifferential settings the EMG was smoothed with
    sources: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.time.size)

    @property
    def duration(self) -> float:
        return len(self) * self.period

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "time": self.time,
            "emg_differential": self.emg_differential,
            "elbow_angle": self.elbow_angle,
            "elbow_velocity": self.elbow_velocity,
            "targets": self.targets,
        }


def _latest(sample_times: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Index of the latest sample at or before each grid time (-1 if none)."""
    return np.searchsorted(sample_times, grid, side="right") - 1


def _hold(sample_times: np.ndarray, values: np.ndarray, grid: np.ndarray, max_gap: float) -> tuple:
    """Zero-order-hold ``values`` onto ``grid``; also a mask of grid steps with a fresh enough sample."""
    idx = _latest(sample_times, grid)
    fresh = idx >= 0
    idx = np.clip(idx, 0, len(sample_times) - 1)
    fresh &= (grid - sample_times[idx]) <= max_gap
    return values[idx], fresh


def _missing_streams(streams: Streams, config: Mapping[str, Any]) -> list[str]:
    """The required streams a bag lacks (the targets may instead come from the glove and the wrist IMU)."""
    topics = config["topics"]
    missing = []
    if streams.emg_time.size == 0:
        missing.append(topics["emg"])
    if streams.joint_time.size == 0:
        missing.append(topics["joint_states"] + " (with {})".format(config["elbow_joint"]))
    if streams.target_time.size == 0 and (streams.glove_time.size == 0 or streams.imu_time.size == 0):
        missing.append(topics["targets"] + " (or {} and {})".format(topics["glove"], topics["imu"]))
    return missing


def _targets(streams: Streams, config: Mapping[str, Any], notes: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """The targets' times and rows: the bag's own, or the demonstration mapping's of the glove and the
    training wrist's roll."""
    if streams.target_time.size > 0:
        return streams.target_time, streams.target
    mapping = DemonstrationMapping(config["demonstration"])
    roll = quaternion_roll(streams.imu_quaternion)
    latest = np.clip(_latest(streams.imu_time, streams.glove_time), 0, streams.imu_time.size - 1)
    notes.append("{}: no {}; targets computed from the glove and the wrist IMU".format(
        streams.report.path, config["topics"]["targets"]))
    return streams.glove_time, mapping.targets(streams.glove, roll[latest], streams.glove_names)


def _elbow_velocity(streams: Streams, config: Mapping[str, Any], angle: np.ndarray, grid: np.ndarray,
                    notes: list[str]) -> np.ndarray:
    """The elbow's velocity on the grid: the one the joint states report, or the angle differentiated."""
    period, max_gap = float(config["plant"]["update_period"]), float(config["alignment"]["max_gap"])
    velocity_source = config["alignment"]["elbow_velocity"]
    reported = streams.joint_velocity[:, streams.joint_names.index(config["elbow_joint"])]
    if velocity_source == "joint_states" and np.isfinite(reported).all():
        return _hold(streams.joint_time, reported, grid, max_gap)[0]
    if velocity_source == "joint_states":
        notes.append("{}: {} carries no usable elbow velocity; it is differentiated".format(
            streams.report.path, config["topics"]["joint_states"]))
    velocity = np.zeros_like(angle)
    velocity[1:] = np.diff(angle) / period
    return velocity


def align_streams(
    streams: Streams, config: Mapping[str, Any], emg: EmgDifferential, notes: list[str]
) -> dict[str, np.ndarray] | None:
    """One bag's streams on the update grid, or None (with a note) if a required stream is missing.

    A fresh copy of ``emg`` smooths each bag, so every bag's filter starts from rest.
    """
    period = float(config["plant"]["update_period"])
    max_gap = float(config["alignment"]["max_gap"])
    path = streams.report.path
    topics = config["topics"]
    missing = _missing_streams(streams, config)
    if missing:
        notes.append("{}: not used, it lacks {}".format(path, ", ".join(missing)))
        return None

    features = EmgDifferential.from_settings(emg.settings())
    differential = features.differential(features.smooth(streams.emg))
    target_t, targets = _targets(streams, config, notes)

    start = max(streams.emg_time[0], streams.joint_time[0], target_t[0])
    end = min(streams.emg_time[-1], streams.joint_time[-1], target_t[-1])
    if not end > start + period:
        notes.append(f"{path}: not used, its streams do not overlap in time")
        return None
    grid = start + period * np.arange(int(np.floor((end - start) / period)) + 1)

    emg_row, emg_fresh = _hold(streams.emg_time, differential, grid, max_gap)
    elbow_col = streams.joint_names.index(config["elbow_joint"])
    angle, joint_fresh = _hold(streams.joint_time, streams.joint_position[:, elbow_col], grid, max_gap)
    velocity = _elbow_velocity(streams, config, angle, grid, notes)
    target_rows, target_fresh = _hold(target_t, targets, grid, max_gap)

    fresh = emg_fresh & joint_fresh & target_fresh
    dropped = int((~fresh).sum())
    if dropped:
        silent = [
            name
            for name, mask in (
                (topics["emg"], emg_fresh),
                (topics["joint_states"], joint_fresh),
                (topics["targets"], target_fresh),
            )
            if not mask.all()
        ]
        notes.append(
            f"{path}: dropped {dropped} update steps ({dropped * period:.1f} s) where "
            f"{' and '.join(silent)} had been silent for more than {max_gap:.2f} s"
        )
    return {
        "time": grid[fresh] - grid[0],
        "emg_differential": emg_row[fresh],
        "elbow_angle": angle[fresh],
        "elbow_velocity": velocity[fresh],
        "targets": target_rows[fresh],
    }


def load_dataset(
    paths: Sequence[str], config: Mapping[str, Any], emg: EmgDifferential | None = None
) -> Dataset:
    """Read and align one or more bags; raises BagError only if none of them gives usable data.

    ``emg`` is how the EMG is smoothed (default: as lfd.yaml's ``proportional_control`` mapping does).
    """
    period = float(config["plant"]["update_period"])
    joints = list(config["learned_joints"])
    emg = emg if emg is not None else EmgDifferential.from_config(config)
    notes: list[str] = []
    parts = []
    # Only the glove joints the demonstration mapping reads (used when a bag has no /lfd/targets).
    mapping = DemonstrationMapping(config["demonstration"])
    glove_joints = [mapping.pitch_joint, *mapping.finger_joints]
    for recording in recordings(paths):
        chunks = []
        for path in recording:
            try:
                chunks.append(
                    read_streams(
                        path,
                        config["topics"],
                        emg_sensors=emg.sensors,
                        imu_sensor=int(config["demonstration"]["imu_sensor"]),
                        joint_names=[config["elbow_joint"]],
                        target_names=joints,
                        glove_names=glove_joints,
                    )
                )
            except BagError as error:
                notes.append(str(error))
        if not chunks:
            continue
        streams = merge_streams(chunks)  # the split chunks of one recording are aligned as one
        notes.extend(streams.report.lines())
        part = align_streams(streams, config, emg, notes)
        if part is not None:
            parts.append(part)
    if not parts:
        raise BagError(
            "no usable demonstration data in {}:\n  {}".format(", ".join(paths), "\n  ".join(notes))
        )
    offset = 0.0
    times = []
    for part in parts:
        times.append(part["time"] + offset)
        offset = times[-1][-1] + period
    return Dataset(
        period=period,
        joints=joints,
        time=np.concatenate(times),
        emg_differential=np.concatenate([p["emg_differential"] for p in parts]),
        elbow_angle=np.concatenate([p["elbow_angle"] for p in parts]),
        elbow_velocity=np.concatenate([p["elbow_velocity"] for p in parts]),
        targets=np.concatenate([p["targets"] for p in parts], axis=0),
        emg=emg.settings(),
        sources=list(paths),
        notes=notes,
    )
