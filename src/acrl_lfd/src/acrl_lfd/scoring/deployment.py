"""Scoring a deployment trial: how closely the deployed joints followed what the user wanted.

A trial is a bag recorded while stored policies drove the arm's learned joints: the EMG, the arm's joint
states (elbow and learned joints) and the user's intended angles of the learned joints (in simulation the
live virtual subject's ``~intent``, the noise-free angles it would demonstrate). Everything is put on the
learning-update grid by zero-order hold, as :mod:`acrl_lfd.demonstrations.dataset` does for a
demonstration, and three trajectories are scored against the intended angles with the thesis's measure
(mean absolute angular error per joint):

* **deployed**: the arm's own learned joints, driven by the policy on the (emulated) arm;
* **predicted**: the same policy driving the learner's simulated joints (``JointPlant``) through the same
  EMG, elbow and targets, what ``evaluate`` would report for this session;
* **reactive**: reactive control on the same simulated joints, the thesis's baseline.

Deployed against predicted says how far the arm (servo speed and acceleration, whole encoder ticks, the
timing of live topics) is from the plant the policy was trained on.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.agent.features import EmgDifferential, Normalizer
from acrl_lfd.agent.policy import Policy
from acrl_lfd.config import merge
from acrl_lfd.demonstrations.bags import BagError, merge_streams, read_streams, recordings
from acrl_lfd.demonstrations.dataset import Dataset, _hold
from acrl_lfd.training.loop import play_policy
from acrl_lfd.training.problem import build_problem, reactive_baseline


@dataclass
class Trial:
    """A deployment trial on the update grid: the learner's inputs, the intended and the deployed angles."""

    data: Dataset  # EMG differential, elbow, intended angles (``targets``), as the learner sees them
    deployed: np.ndarray  # (n, joints) the arm's learned joints [rad]
    notes: list[str] = field(default_factory=list)


def trial_config(config: Mapping[str, Any], intent_topic: str) -> dict[str, Any]:
    """``config`` with the intended angles read from ``intent_topic`` instead of the targets topic."""
    return merge(dict(config), {"topics": {"targets": intent_topic}})


def read_trial(paths: Sequence[str], config: Mapping[str, Any], emg: EmgDifferential) -> Trial:
    """The trial in ``paths`` (one bag or the chunks of one recording) on the update grid.

    ``config`` is lfd.yaml's (its ``topics.targets`` names the intended angles, see :func:`trial_config`);
    ``emg`` smooths the EMG (the policy's own settings). Raises BagError when a stream is missing or the
    streams never overlap.
    """
    if len(recordings(paths)) != 1:
        raise BagError("a trial is one recording: {}".format(", ".join(paths)))
    joints = list(config["learned_joints"])
    elbow = config["elbow_joint"]
    topics = config["topics"]
    imu_sensor = int(config["demonstration"]["imu_sensor"])
    streams = merge_streams([
        read_streams(path, topics, emg_sensors=emg.sensors, imu_sensor=imu_sensor,
                     joint_names=[elbow, *joints], target_names=joints, glove_names=[])
        for path in paths
    ])  # fmt: skip
    notes = streams.report.lines()
    missing = [name for name, times in ((topics["emg"], streams.emg_time),
                                        (topics["joint_states"], streams.joint_time),
                                        (topics["targets"], streams.target_time)) if times.size == 0]
    if missing:
        raise BagError("{}: the trial lacks {}".format(", ".join(paths), ", ".join(missing)))
    period = float(config["plant"]["update_period"])
    max_gap = float(config["alignment"]["max_gap"])
    start = max(streams.emg_time[0], streams.joint_time[0], streams.target_time[0])
    end = min(streams.emg_time[-1], streams.joint_time[-1], streams.target_time[-1])
    if not end > start + period:
        raise BagError("{}: the trial's streams do not overlap in time".format(", ".join(paths)))
    grid = start + period * np.arange(int(np.floor((end - start) / period)) + 1)

    smoother = EmgDifferential.from_settings(emg.settings())
    differential = smoother.differential(smoother.smooth(streams.emg))
    emg_row, emg_fresh = _hold(streams.emg_time, differential, grid, max_gap)
    arm, arm_fresh = _hold(streams.joint_time, streams.joint_position, grid, max_gap)
    velocity = streams.joint_velocity[:, 0]
    if config["alignment"]["elbow_velocity"] == "joint_states" and np.isfinite(velocity).all():
        elbow_velocity, _ = _hold(streams.joint_time, velocity, grid, max_gap)
    else:
        elbow_velocity = np.zeros(grid.size)
        elbow_velocity[1:] = np.diff(arm[:, 0]) / period
    intended, intent_fresh = _hold(streams.target_time, streams.target, grid, max_gap)
    fresh = emg_fresh & arm_fresh & intent_fresh
    if not fresh.any():
        raise BagError("{}: no update step has every stream fresh".format(", ".join(paths)))
    dropped = int((~fresh).sum())
    if dropped:
        notes.append(f"dropped {dropped} update steps ({dropped * period:.1f} s) where a stream had been "
                     f"silent for more than {max_gap:.2f} s")
    data = Dataset(
        period=period, joints=joints, time=grid[fresh] - grid[0], emg_differential=emg_row[fresh],
        elbow_angle=arm[fresh, 0], elbow_velocity=elbow_velocity[fresh], targets=intended[fresh],
        emg=emg.settings(), sources=list(paths), notes=notes,
    )  # fmt: skip
    return Trial(data=data, deployed=arm[fresh, 1:], notes=notes)


@dataclass
class TrialScore:
    """Per joint mean absolute error [rad] of the deployed, predicted and reactive trajectories."""

    joints: list[str]
    seconds: float
    deployed: np.ndarray
    predicted: np.ndarray
    reactive: np.ndarray
    angles: dict[str, np.ndarray]  # "target", "deployed", "predicted", "reactive": (n, joints); "elbow"

    def to_dict(self) -> dict[str, Any]:
        return {
            "seconds": self.seconds,
            "joints": {
                joint: {
                    "deployed": float(self.deployed[j]),
                    "predicted": float(self.predicted[j]),
                    "reactive": float(self.reactive[j]),
                    "deployed_to_reactive": ratio(self.deployed[j], self.reactive[j]),
                }
                for j, joint in enumerate(self.joints)
            },
        }


def ratio(value: float, reference: float) -> float | None:
    return float(value / reference) if reference > 0 else None


def mean_error(targets: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """The thesis's measure: mean absolute angular error per joint (column)."""
    return np.abs(np.asarray(targets) - np.asarray(angles)).mean(axis=0)


def score_trial(trial: Trial, policy: Policy) -> TrialScore:
    """The deployed error beside what the policy and reactive control do on the learner's plant."""
    meta = policy.metadata
    if list(trial.data.joints) != list(policy.joints):
        raise ValueError(f"the trial has joints {trial.data.joints}, the policy {policy.joints}")
    limits = {j: tuple(meta["joint_limits"][j]) for j in policy.joints}
    data = trial.data
    problem = build_problem(meta["config"], meta["preset"], {}, data, data, Normalizer(meta["normalization"]),
                            limits)
    predicted = play_policy(problem, policy.coder, policy.learners, problem.test_signals,
                            problem.test_targets)
    reactive = reactive_baseline(problem)["test_angles"]
    targets = problem.test_targets
    return TrialScore(
        joints=list(policy.joints), seconds=data.duration, deployed=mean_error(targets, trial.deployed),
        predicted=mean_error(targets, predicted), reactive=mean_error(targets, reactive),
        angles={"target": targets, "deployed": trial.deployed, "predicted": predicted, "reactive": reactive,
                "elbow": data.elbow_angle},
    )  # fmt: skip
