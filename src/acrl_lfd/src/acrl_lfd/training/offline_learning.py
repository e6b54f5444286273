"""Offline learning from demonstrations (the thesis's Phase II): ACRL learners on a simulated arm.

The aligned demonstration is played through :class:`acrl_lfd.training.plant.JointPlant` over and over for a
simulated duration. At every update step each learned joint's ACRL learner sees its state
``<s_1, theta_e, dtheta_e, theta_j>`` and the reward ``-|theta*_j - theta_j|`` of the step that led there,
learns, and (when its previous action has persisted long enough) samples a new velocity. The elbow is
the user's, from the bag; only the learned joints move in the plant.

Runs with different seeds are independent and run in parallel processes (spawn-safe: every input is
plain arrays and dicts). A run returns its error per window, held-out test errors at checkpoints, short
trajectory excerpts, and writes its policy file.

The loop is written for a low per-step overhead: the demonstration's normalized signals are
precomputed, the plant works in place on small arrays, and nothing is looked up by name inside it.
"""

from __future__ import annotations

import copy
import math
import multiprocessing
import time
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from acrl_lfd.agent.features import Normalizer, reactive_trajectory
from acrl_lfd.agent.learner_step import LearnerStep, Observer, capped_acrl, hold_steps
from acrl_lfd.agent.limit_guard import GuardedCommand, LimitGuard, at_limit_fraction
from acrl_lfd.agent.policy import Policy, code_version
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


def make_plant(problem: Problem, targets: np.ndarray, start: Sequence[float] | None = None) -> JointPlant:
    """The simulated joints at ``start`` [rad] (default: where ``plant.start`` says)."""
    plant = JointPlant(problem.lower, problem.upper, problem.period, problem.bound, problem.lag)
    if start is None:
        start = targets[0] if problem.start == "target" else 0.5 * (problem.lower + problem.upper)
    plant.reset(start)
    return plant


def make_observer(problem: Problem, coder: TileCoder) -> Observer:
    return Observer(coder, problem.angle_lo, problem.angle_span)


def play_policy(
    problem: Problem,
    coder: TileCoder,
    learners: ACRLGroup,
    signals_: np.ndarray,
    targets: np.ndarray,
    action: str = "mean",
    seed: int = 0,
    start: Sequence[float] | None = None,
) -> np.ndarray:
    """Angles (n, J) of frozen learners driving the plant through a demonstration (no learning).

    The action is the policy mean (``"mean"``, the deployed behaviour) or a sample (``"sample"``); like
    in training it is held for the action period. The joints start at ``start`` (default: as configured),
    e.g. where an arm was when a policy was deployed on it.
    """
    plant = make_plant(problem, targets, start)
    n, joints = targets.shape
    angles = np.empty((n, joints))
    step = LearnerStep(
        learners, make_observer(problem, coder), problem.hold_steps, problem.bound,
        learn=False, action=action, seed=seed, command=make_command(problem),
    )
    positions = plant.positions
    for k in range(n):
        angles[k] = positions
        plant.advance(step(signals_[k], positions, targets[k]))
    return angles


def _progress_noop(done: int) -> None:
    return None


def run_training(
    problem: Problem,
    run: int,
    seed: int,
    policy_path: str | None = None,
    progress: Callable[[int], None] = _progress_noop,
    progress_every: int = 1000,
) -> dict[str, Any]:
    """One independent learning run; returns its metrics and writes its policy to ``policy_path``."""
    started = time.perf_counter()
    preset = problem.preset
    coder = TileCoder.from_config(preset["tiles"])
    joints = len(problem.joints)
    learners = ACRLGroup.for_coder(learner_settings(problem), coder, joints, seed=seed)
    data, targets = problem.train_signals, problem.train_targets
    n = targets.shape[0]
    plant = make_plant(problem, targets)
    total, window_steps, hold = problem.total_steps, problem.window_steps, problem.hold_steps
    n_windows = math.ceil(total / window_steps)
    window_error = np.zeros((n_windows, joints))
    traj = min(problem.trajectory_steps, total)
    early = np.full((traj, joints), np.nan)
    late = np.full((traj, joints), np.nan)
    late_start = total - traj
    checkpoints = list(problem.checkpoints)
    test_errors: list[np.ndarray] = []
    test_steps: list[int] = []
    test_at_limit: list[np.ndarray] = []
    test_angles: np.ndarray | None = None
    test_wall = 0.0
    margin = problem.limit_guard["margin"] if problem.limit_guard is not None else 0.0

    def score_test(step: int) -> None:
        nonlocal test_angles, test_wall
        if problem.test_targets is None:
            return
        began = time.perf_counter()
        angles = play_policy(
            problem,
            coder,
            learners,
            problem.test_signals,
            problem.test_targets,
            problem.test_action,
            seed=seed,
        )
        test_errors.append(np.abs(problem.test_targets - angles).mean(axis=0))
        test_at_limit.append(at_limit_fraction(angles, problem.lower, problem.upper, margin))
        test_steps.append(step)
        test_angles = angles
        test_wall += time.perf_counter() - began

    if checkpoints and checkpoints[0] == 0:
        score_test(0)
        checkpoints.pop(0)
    next_check = checkpoints.pop(0) if checkpoints else -1

    # The loop: per step, the shared learner step (the error = -reward of the state reached, the learners'
    # update with it, a new action when the held one has persisted long enough), then the plant's move.
    # Everything it touches is preallocated; the signals are precomputed rows.
    command = make_command(problem, learners)
    step = LearnerStep(learners, make_observer(problem, coder), hold, problem.bound, command=command)
    advance = plant.advance
    positions = plant.positions
    rewards = step.rewards
    guard = None if command is None else command.guard
    window_at_limit = np.zeros((n_windows, joints))  # fraction of each window's steps at a limit
    guard_steps = np.zeros(joints, dtype=np.int64)  # steps the guard drove the joint
    err_sum = np.zeros(joints)
    i = 0
    w = 0
    w_end = window_steps
    count = 0
    for k in range(total):
        commands = step(data[i], positions, targets[i])
        err_sum -= rewards  # the error is -reward
        count += 1
        if k < traj:
            early[k] = positions
        if k >= late_start:
            late[k - late_start] = positions
        advance(commands)
        if guard is not None:
            window_at_limit[w] += guard.at_limit
            guard_steps += guard.taken
        i += 1
        if i == n:
            i = 0
        if k + 1 == w_end or k + 1 == total:
            window_at_limit[w] /= count
            np.divide(err_sum, count, out=window_error[w])
            err_sum[:] = 0.0
            count = 0
            w += 1
            w_end += window_steps
        if k + 1 == next_check:
            score_test(k + 1)
            next_check = checkpoints.pop(0) if checkpoints else -1
        if (k + 1) % progress_every == 0:
            progress(progress_every)
    progress(total % progress_every)
    wall = time.perf_counter() - started

    if policy_path is not None:
        metadata = dict(
            problem.metadata,
            preset=problem.preset_name,
            run=run,
            seed=seed,
            joints=problem.joints,
            code_version=code_version(),
            hash_seed=coder.hash_seed,
            simulated_minutes=total * problem.period / 60.0,
            final_test_error=test_errors[-1].tolist() if test_errors else None,
        )
        Policy(metadata, coder, learners).save(policy_path)
    return {
        "run": run,
        "seed": seed,
        "wall_seconds": wall,
        "test_wall_seconds": test_wall,
        "steps": total,
        "window_error": window_error,
        "test_error": np.array(test_errors) if test_errors else np.zeros((0, joints)),
        "test_steps": np.array(test_steps, dtype=np.int64),
        "window_at_limit": window_at_limit,
        "test_at_limit": np.array(test_at_limit) if test_at_limit else np.zeros((0, joints)),
        "guard_seconds": guard_steps * problem.period,
        "test_angles": test_angles,
        "early_angles": early,
        "late_angles": late,
        "late_start": late_start,
        "final_sigma": learners.sigma,
        "policy_path": policy_path,
    }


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


# ---------------------------------------------------------------------------------------------------------
# Parallel runs

_QUEUE: Any = None


def _init_worker(queue: Any) -> None:
    """Give a worker process the queue its runs report progress on."""
    global _QUEUE
    _QUEUE = queue


def _worker(args: tuple) -> dict[str, Any]:
    problem, run, seed, policy_path, progress_every = args

    def progress(done: int) -> None:
        if _QUEUE is not None and done:
            _QUEUE.put(done)

    return run_training(problem, run, seed, policy_path, progress, progress_every)


def run_all(
    problem: Problem,
    seeds: Sequence[int],
    policy_paths: Sequence[str | None],
    workers: int,
    progress: Callable[[int], None] = _progress_noop,
) -> list[dict[str, Any]]:
    """Every seed's run, in parallel processes when ``workers > 1``; results in seed order."""
    progress_every = max(1, problem.total_steps // 200)
    jobs = [
        (problem, run, seed, path, progress_every)
        for run, (seed, path) in enumerate(zip(seeds, policy_paths))
    ]
    if workers <= 1 or len(jobs) == 1:
        return [
            run_training(problem, run, seed, path, progress, progress_every)
            for problem, run, seed, path, _ in jobs
        ]
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    results: dict[int, dict[str, Any]] = {}
    with context.Pool(processes=min(workers, len(jobs)), initializer=_init_worker, initargs=(queue,)) as pool:
        pending = pool.map_async(_worker, jobs, chunksize=1)
        while True:
            try:
                progress(queue.get(timeout=0.2))
            except Exception:  # queue.Empty: nothing new; check whether the runs are done
                if pending.ready():
                    break
        for result in pending.get():
            results[result["run"]] = result
        while not queue.empty():
            progress(queue.get())
    return [results[run] for run in sorted(results)]
