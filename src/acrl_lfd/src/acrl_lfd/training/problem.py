"""A training problem of offline learning from demonstrations (the thesis's Phase II), as plain data.

Everything a run needs (the preset, the plant's settings, the demonstration's normalized signals and
targets, the checkpoints) is held as arrays and dicts, so that a problem can be sent to worker processes
and to other machines; the pieces every loop over it builds (the simulated joints, the observer, the
command through the limit guard) are made here, for one run or a batch of seeds side by side.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.agent.features import Normalizer, reactive_trajectory
from acrl_lfd.agent.learner_step import Observer, capped_acrl, hold_steps
from acrl_lfd.agent.limit_guard import GuardedCommand, LimitGuard
from acrl_lfd.demonstrations.dataset import Dataset
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.training.plant import JointPlant


@dataclass
class Problem:
    """Everything one run needs, as plain data (it is sent to worker processes)."""

    preset_name: str
    preset: dict[str, Any]
    joints: list[str]
    period: float
    hold_steps: int
    bound: float
    lag: float
    lower: np.ndarray  # (J,) joint limits [rad]
    upper: np.ndarray
    angle_lo: np.ndarray  # (J,) normalization of each joint's own angle
    angle_span: np.ndarray
    start: str  # "target" | "center"
    train_signals: np.ndarray  # (n, 3) normalized s_1, theta_e, dtheta_e
    train_targets: np.ndarray  # (n, J) [rad]
    test_signals: np.ndarray | None
    test_targets: np.ndarray | None
    total_steps: int
    window_steps: int
    checkpoints: list[int]  # training steps after which the test data is scored (0 = untrained)
    trajectory_steps: int
    test_action: str
    metadata: dict[str, Any]
    limit_guard: dict[str, Any] | None = None  # lfd.yaml's plant.limit_guard (None: off, no bookkeeping)
    policy_sigma_max: float | None = None  # lfd.yaml's plant.policy_sigma_max (None: the preset's sigma_max)


def signals(dataset: Dataset, normalizer: Normalizer) -> np.ndarray:
    """The demonstration's normalized (s_1, theta_e, dtheta_e) rows, computed once per dataset."""
    return np.stack(
        [
            normalizer("emg_differential", dataset.emg_differential),
            normalizer("elbow_angle", dataset.elbow_angle),
            normalizer("elbow_velocity", dataset.elbow_velocity),
        ],
        axis=1,
    )


def build_problem(
    config: Mapping[str, Any],
    preset_name: str,
    preset: Mapping[str, Any],
    train: Dataset,
    test: Dataset | None,
    normalizer: Normalizer,
    limits: Mapping[str, Sequence[float]],
    metadata: Mapping[str, Any] | None = None,
) -> Problem:
    """A training problem from the (checked) configuration, the preset and aligned data."""
    plant, training = config["plant"], config["training"]
    period = float(plant["update_period"])
    if abs(train.period - period) > 1e-12 or (test is not None and abs(test.period - period) > 1e-12):
        raise ValueError("datasets were aligned at another update period than plant.update_period")
    joints = list(config["learned_joints"])
    total = round(
        float(training["duration_minutes"]) * 60.0 / period
    )
    window = max(
        1, round(float(training["window_minutes"]) * 60.0 / period)
    )
    n_checks = int(training["test_checkpoints"])
    checkpoints = sorted(
        {0, total} | {round(total * (c + 1) / (n_checks + 1)) for c in range(max(n_checks, 0))}
    )
    if test is not None and test.emg != train.emg:
        raise ValueError("the training and test data were smoothed with other EMG settings")
    # what a policy file needs to be used again, from what this problem is made of
    recorded = {
        "config": copy.deepcopy(dict(config)),
        "emg": dict(train.emg),
        "normalization": normalizer.to_dict(),
        "joint_limits": {j: [float(v) for v in limits[j]] for j in joints},
    }
    ranges = [normalizer.lo_hi(j) for j in joints]
    return Problem(
        preset_name=preset_name,
        preset=dict(preset),
        joints=joints,
        period=period,
        hold_steps=hold_steps(period, float(plant["action_period"])),
        bound=float(plant["velocity_bound"]),
        lag=float(plant["servo_lag"]),
        lower=np.array([limits[j][0] for j in joints], dtype=np.float64),
        upper=np.array([limits[j][1] for j in joints], dtype=np.float64),
        angle_lo=np.array([r[0] for r in ranges]),
        angle_span=np.array([r[1] - r[0] for r in ranges]),
        start=plant["start"],
        train_signals=signals(train, normalizer),
        train_targets=np.asarray(train.targets, dtype=np.float64),
        test_signals=None if test is None else signals(test, normalizer),
        test_targets=None if test is None else np.asarray(test.targets, dtype=np.float64),
        total_steps=total,
        window_steps=window,
        checkpoints=checkpoints,
        trajectory_steps=max(
            1,
            round(
                float(training["trajectory_seconds"]) / period
            ),
        ),
        test_action=training["test_action"],
        metadata={**recorded, **(metadata or {})},
        limit_guard=dict(plant["limit_guard"]) if "limit_guard" in plant else None,
        policy_sigma_max=plant.get("policy_sigma_max"),
    )


def learner_settings(problem: Problem) -> dict[str, Any]:
    """The run's ``acrl`` settings: the preset's, with the plant's ceiling on sigma."""
    return capped_acrl(problem.preset["acrl"], problem.policy_sigma_max)


def make_guard(problem: Problem, batch: int = 1) -> LimitGuard | None:
    """The limit guard every command of a run goes through (``None`` when the problem has no settings).

    With ``batch`` > 1 it guards that many runs' joints side by side (seeds in lockstep), each as alone.
    """
    if problem.limit_guard is None:
        return None
    plant = {"update_period": problem.period, "limit_guard": problem.limit_guard}
    return LimitGuard.from_config(plant, np.tile(problem.lower, batch), np.tile(problem.upper, batch))


def make_command(
    problem: Problem, learners: ACRLGroup | None = None, batch: int = 1
) -> GuardedCommand | None:
    """The learner step's command: through the limit guard, or ``None`` (the step's velocity bound alone)."""
    guard = make_guard(problem, batch)
    if guard is None:
        return None
    return GuardedCommand(guard, problem.bound, learners)


def make_plant(
    problem: Problem, targets: np.ndarray, start: Sequence[float] | None = None, batch: int = 1
) -> JointPlant:
    """The simulated joints at ``start`` [rad] (default: where ``plant.start`` says), once per seed of a
    batch of ``batch`` runs side by side."""
    lower, upper = np.tile(problem.lower, batch), np.tile(problem.upper, batch)
    plant = JointPlant(lower, upper, problem.period, problem.bound, problem.lag)
    if start is None:
        start = targets[0] if problem.start == "target" else 0.5 * (problem.lower + problem.upper)
    plant.reset(np.tile(start, batch))
    return plant


def make_observer(problem: Problem, coder: TileCoder, batch: int = 1) -> Observer:
    """The learners' observer of every joint of ``batch`` runs side by side."""
    return Observer(coder, np.tile(problem.angle_lo, batch), np.tile(problem.angle_span, batch))


def reactive_baseline(problem: Problem) -> dict[str, np.ndarray]:
    """Reactive control's angles and errors on the training data (one pass) and the test data."""
    out = {}
    for name, targets in (("train", problem.train_targets), ("test", problem.test_targets)):
        if targets is None:
            continue
        angles = reactive_trajectory(targets, make_plant(problem, targets))
        out[name + "_angles"] = angles
        out[name + "_error"] = np.abs(targets - angles)
    # Error per training window, over the data steps each window covers when the data is cycled.
    n = problem.train_targets.shape[0]
    steps = np.arange(problem.total_steps) % n
    errors = out["train_error"][steps]
    n_windows = math.ceil(problem.total_steps / problem.window_steps)
    out["train_window_error"] = np.array(
        [
            errors[w * problem.window_steps : (w + 1) * problem.window_steps].mean(axis=0)
            for w in range(n_windows)
        ]
    )
    return out
