"""The training loop: ACRL learners on the simulated arm, for one run or a batch of seeds in lockstep.

The aligned demonstration is played through :class:`acrl_lfd.training.plant.JointPlant` over and over
for a simulated duration. At every update step each learned joint's learner sees its state
``<s_1, theta_e, dtheta_e, theta_j>`` and the reward ``-|theta*_j - theta_j|`` of the step that led there,
learns, and (when its previous action has persisted long enough) samples a new velocity: the
:class:`~acrl_lfd.agent.learner_step.LearnerStep` that the online learner and deployment run too. The
elbow is the user's, from the bag; only the learned joints move in the plant.

``train`` runs one seed per call (in parallel processes, :mod:`acrl_lfd.training.parallel`); a sweep's
task runs a batch of a cell's seeds together, since they share everything but their seed: one
:class:`~acrl_lfd.learning.acrl_group.ACRLGroup` holds every seed's learners (a block of the learned
joints per seed, each block with its own noise generator), one tile-coder call codes every seed's states
and one plant moves every seed's joints. The per-step cost of Python and numpy's call overhead is then
shared by the seeds, so a batch of ten runs costs a few times one run rather than ten. The arithmetic is
elementwise, so each seed's result is the one it has alone, to the last bit.

The loop is written for a low per-step overhead: the demonstration's normalized signals are
precomputed, the plant works in place on small arrays, and nothing is looked up by name inside it.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Sequence

import numpy as np

from acrl_lfd.agent.learner_step import LearnerStep
from acrl_lfd.agent.limit_guard import at_limit_fraction
from acrl_lfd.agent.policy import Policy, code_version
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.training.problem import Problem, learner_settings, make_command, make_observer, make_plant


def play_policy(
    problem: Problem,
    coder: TileCoder,
    learners: ACRLGroup,
    signals_: np.ndarray,
    targets: np.ndarray,
    action: str = "mean",
    seed: int | Sequence[int] = 0,
    start: Sequence[float] | None = None,
) -> np.ndarray:
    """Angles (n, joints) of frozen learners driving the plant through a demonstration (no learning).

    The action is the policy mean (``"mean"``, the deployed behaviour) or a sample (``"sample"``); like
    in training it is held for the action period. With a list of seeds, ``learners`` are a batch of that
    many runs' (a block of the learned joints each) and each block samples from its own seed, as it does
    alone. The joints start at ``start`` (default: as configured), e.g. where an arm was when a policy was
    deployed on it.
    """
    batch = 1 if isinstance(seed, (int, np.integer)) else len(seed)
    plant = make_plant(problem, targets, start, batch)
    n, joints = targets.shape
    angles = np.empty((n, joints * batch))
    step = LearnerStep(
        learners, make_observer(problem, coder, batch), problem.hold_steps, problem.bound,
        learn=False, action=action, seed=seed, command=make_command(problem, batch=batch),
    )
    tiled = np.tile(targets, (1, batch)) if batch > 1 else targets
    positions = plant.positions
    for k in range(n):
        angles[k] = positions
        plant.advance(step(signals_[k], positions, tiled[k]))
    return angles


class TestScores:
    """The held-out session scored at the problem's checkpoints, for every seed of a run's batch."""

    def __init__(self, problem: Problem, coder: TileCoder, learners: ACRLGroup, seeds: Sequence[int]) -> None:
        self.problem, self.coder, self.learners, self.seeds = problem, coder, learners, list(seeds)
        self.errors: list[list[np.ndarray]] = [[] for _ in self.seeds]
        self.at_limit: list[list[np.ndarray]] = [[] for _ in self.seeds]
        self.steps: list[int] = []
        self.angles: np.ndarray | None = None  # of the last checkpoint, every seed's joints
        self.wall = 0.0
        self.margin = problem.limit_guard["margin"] if problem.limit_guard is not None else 0.0

    def __call__(self, step: int) -> None:
        """Score the learners as they are after ``step`` training steps."""
        p = self.problem
        if p.test_targets is None:
            return
        began = time.perf_counter()
        angles = play_policy(p, self.coder, self.learners, p.test_signals, p.test_targets, p.test_action,
                             seed=self.seeds)
        joints = len(p.joints)
        for b in range(len(self.seeds)):
            mine = angles[:, b * joints : (b + 1) * joints]
            self.errors[b].append(np.abs(p.test_targets - mine).mean(axis=0))
            self.at_limit[b].append(at_limit_fraction(mine, p.lower, p.upper, self.margin))
        self.steps.append(step)
        self.angles = angles
        self.wall += time.perf_counter() - began

    def of(self, b: int) -> tuple[np.ndarray, np.ndarray]:
        """Seed ``b``'s test errors and fractions at a limit, (checkpoints, joints) each."""
        joints = len(self.problem.joints)
        errors = np.array(self.errors[b]) if self.errors[b] else np.zeros((0, joints))
        at_limit = np.array(self.at_limit[b]) if self.at_limit[b] else np.zeros((0, joints))
        return errors, at_limit


class Record:
    """What the loop keeps of a run: the error and the time at a limit per window, the trajectories'
    first and last stretches, the steps the limit guard drove each joint."""

    def __init__(self, problem: Problem, width: int) -> None:
        total = problem.total_steps
        self.n_windows = math.ceil(total / problem.window_steps)
        self.window_error = np.zeros((self.n_windows, width))
        self.window_at_limit = np.zeros((self.n_windows, width))  # fraction of each window's steps
        self.traj = min(problem.trajectory_steps, total)
        self.early = np.full((self.traj, width), np.nan)
        self.late = np.full((self.traj, width), np.nan)
        self.late_start = total - self.traj
        self.guard_steps = np.zeros(width, dtype=np.int64)


def no_progress(done: int) -> None:
    """The default progress report: none."""


def run_training(
    problem: Problem,
    seeds: Sequence[int],
    runs: Sequence[int] | None = None,
    policy_paths: Sequence[str | None] | None = None,
    progress: Callable[[int], None] = no_progress,
    progress_every: int = 1000,
) -> list[dict[str, Any]]:
    """Independent learning runs, one per seed, advanced together; one result per seed, in order.

    Each result holds the run's errors per window, its held-out test errors at the checkpoints, short
    trajectory excerpts and its final sigma; its policy is written to its ``policy_paths`` entry (None:
    not written). ``wall_seconds`` and ``test_wall_seconds`` are the batch's, shared by its runs (``batch``
    says how many). ``progress`` is told simulated steps of all the runs together.
    """
    seeds = [int(s) for s in seeds]
    batch = len(seeds)
    if batch < 1:
        raise ValueError("at least one seed is needed")
    runs = list(range(batch)) if runs is None else [int(r) for r in runs]
    paths = list(policy_paths) if policy_paths is not None else [None] * batch
    if len(runs) != batch or len(paths) != batch:
        raise ValueError("runs and policy_paths must give one entry per seed")
    started = time.perf_counter()
    coder = TileCoder.from_config(problem.preset["tiles"])
    learners = ACRLGroup.for_coder(learner_settings(problem), coder, batch * len(problem.joints), seed=seeds)
    scores = TestScores(problem, coder, learners, seeds)
    record = _train(problem, coder, learners, scores, progress, progress_every)
    wall = time.perf_counter() - started
    return [
        _result(problem, coder, learners, record, scores, b, run, path, wall)
        for b, (run, path) in enumerate(zip(runs, paths))
    ]


def _train(
    problem: Problem,
    coder: TileCoder,
    learners: ACRLGroup,
    scores: TestScores,
    progress: Callable[[int], None],
    progress_every: int,
) -> Record:
    """The loop itself: per step, the learner step (the error = -reward of the state reached, the
    learners' update with it, a new action when the held one has persisted long enough), then the
    plant's move. Everything it touches is preallocated; the signals are precomputed rows."""
    batch = len(scores.seeds)
    width = learners.learners
    record = Record(problem, width)
    data = problem.train_signals
    targets = np.tile(problem.train_targets, (1, batch))
    n, total, window_steps = targets.shape[0], problem.total_steps, problem.window_steps
    plant = make_plant(problem, problem.train_targets, batch=batch)
    checkpoints = list(problem.checkpoints)
    if checkpoints and checkpoints[0] == 0:
        scores(0)
        checkpoints.pop(0)
    next_check = checkpoints.pop(0) if checkpoints else -1
    command = make_command(problem, learners, batch)
    step = LearnerStep(learners, make_observer(problem, coder, batch), problem.hold_steps, problem.bound,
                       command=command)
    advance, positions, rewards = plant.advance, plant.positions, step.rewards
    guard = None if command is None else command.guard
    traj, late_start, early, late = record.traj, record.late_start, record.early, record.late
    window_at_limit, guard_steps = record.window_at_limit, record.guard_steps
    err_sum = np.zeros(width)
    i = w = count = 0
    w_end = window_steps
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
            np.divide(err_sum, count, out=record.window_error[w])
            err_sum[:] = 0.0
            count = 0
            w += 1
            w_end += window_steps
        if k + 1 == next_check:
            scores(k + 1)
            next_check = checkpoints.pop(0) if checkpoints else -1
        if (k + 1) % progress_every == 0:
            progress(progress_every * batch)
    progress((total % progress_every) * batch)
    return record


def _result(
    problem: Problem,
    coder: TileCoder,
    learners: ACRLGroup,
    record: Record,
    scores: TestScores,
    b: int,
    run: int,
    path: str | None,
    wall: float,
) -> dict[str, Any]:
    """Seed ``b``'s result, and its policy written to ``path``."""
    joints = len(problem.joints)
    mine = slice(b * joints, (b + 1) * joints)
    seed = scores.seeds[b]
    errors, at_limit = scores.of(b)
    if path is not None:
        metadata = dict(
            problem.metadata,
            preset=problem.preset_name,
            run=run,
            seed=seed,
            joints=problem.joints,
            code_version=code_version(),
            hash_seed=coder.hash_seed,
            simulated_minutes=problem.total_steps * problem.period / 60.0,
            final_test_error=errors[-1].tolist() if len(errors) else None,
        )
        Policy(metadata, coder, learners.member(b)).save(path)
    return {
        "run": run,
        "seed": seed,
        "wall_seconds": wall,
        "test_wall_seconds": scores.wall,
        "batch": len(scores.seeds),
        "steps": problem.total_steps,
        "window_error": record.window_error[:, mine].copy(),
        "test_error": errors,
        "test_steps": np.array(scores.steps, dtype=np.int64),
        "window_at_limit": record.window_at_limit[:, mine].copy(),
        "test_at_limit": at_limit,
        "guard_seconds": record.guard_steps[mine] * problem.period,
        "test_angles": None if scores.angles is None else scores.angles[:, mine].copy(),
        "early_angles": record.early[:, mine].copy(),
        "late_angles": record.late[:, mine].copy(),
        "late_start": record.late_start,
        "final_sigma": learners.sigma[mine].copy(),
        "policy_path": path,
    }
