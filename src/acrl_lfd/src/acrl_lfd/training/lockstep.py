"""Several seeds of one training problem in lockstep: seeds x joints in the same numpy calls.

The runs of a parameter study's cell share everything but their seed, so they can advance together: one
:class:`~acrl_lfd.learning.acrl_group.ACRLGroup` holds every seed's learners (a block of the learned joints
per seed, each block with its own noise generator), one tile-coder call codes every seed's states, and one
:class:`~acrl_lfd.training.plant.BatchedJointPlant` moves every seed's joints. The per-step cost of Python and
numpy's call overhead is then shared by the seeds, and the learners' deferred weight step touches only
the active features, so a batch of ten runs costs a few times one run rather than ten.

Each seed's result is the one :func:`acrl_lfd.training.offline_learning.run_training` gives for that seed
alone, to the last bit: the loop below is that one with a batch axis, elementwise the same arithmetic
(the tests compare the two).
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Sequence

import numpy as np

from acrl_lfd.agent.features import reward
from acrl_lfd.agent.limit_guard import at_limit_fraction
from acrl_lfd.agent.policy import Policy, code_version
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.tiles import HistoryCoder, TileCoder
from acrl_lfd.training.offline_learning import Problem, learner_settings, make_command
from acrl_lfd.training.plant import BatchedJointPlant


def batched_plant(problem: Problem, targets: np.ndarray, batch: int) -> BatchedJointPlant:
    """The plant of :func:`~acrl_lfd.training.offline_learning.make_plant`, once per seed of the batch."""
    lower, upper = np.tile(problem.lower, batch), np.tile(problem.upper, batch)
    plant = BatchedJointPlant(lower, upper, problem.period, problem.bound, problem.lag)
    start = targets[0] if problem.start == "target" else 0.5 * (problem.lower + problem.upper)
    plant.reset(np.tile(start, batch))
    return plant


class BatchedObserver:
    """Every seed's and joint's tile-coder input <s_1, theta_e, dtheta_e, theta_j>, coded in one call."""

    def __init__(self, problem: Problem, coder: TileCoder, batch: int) -> None:
        rows = batch * len(problem.joints)
        self.obs = np.empty((rows, 4))
        self.lo = np.tile(problem.angle_lo, batch)
        self.inv_span = np.tile(1.0 / problem.angle_span, batch)
        self._angle = np.empty(rows)
        if coder.history == 1:
            self._code = coder.active_batch
        else:
            self._code = HistoryCoder(coder, batch=rows).push

    def features(self, row: np.ndarray, angles: np.ndarray) -> np.ndarray:
        """Active features (seeds x joints, m) of the shared signals row and every joint's angle."""
        obs, u = self.obs, self._angle
        obs[:, :3] = row
        np.subtract(angles, self.lo, out=u)
        u *= self.inv_span
        np.maximum(u, 0.0, out=u)
        np.minimum(u, 1.0, out=u)
        obs[:, 3] = u
        return self._code(obs)


def play_policies(
    problem: Problem,
    coder: TileCoder,
    learners: ACRLGroup,
    seeds: Sequence[int],
    signals_: np.ndarray,
    targets: np.ndarray,
    action: str = "mean",
) -> np.ndarray:
    """:func:`~acrl_lfd.training.offline_learning.play_policy` of every seed's frozen learners at once.

    Returns the angles (n, seeds x joints); a sampled action draws each seed's noise from a generator
    seeded with that seed, as the single run does.
    """
    batch, joints = len(seeds), targets.shape[1]
    plant = batched_plant(problem, targets, batch)
    n = targets.shape[0]
    angles = np.empty((n, batch * joints))
    observer = BatchedObserver(problem, coder, batch)
    actions = np.zeros(batch * joints)
    rngs = [np.random.default_rng(seed) for seed in seeds]
    noise = np.zeros(batch * joints)
    hold = problem.hold_steps
    positions = plant.positions
    command = make_command(problem, batch=batch)
    for k in range(n):
        angles[k] = positions
        x = observer.features(signals_[k], positions)
        if k % hold == 0:
            mu, sigma = learners.policy(x)
            if action == "mean":
                actions = mu
            else:
                for b, rng in enumerate(rngs):
                    noise[b * joints : (b + 1) * joints] = rng.standard_normal(joints)
                actions = mu + sigma * noise
        plant.advance(actions if command is None else command(positions, actions))
    return angles


def _progress_noop(done: int) -> None:
    return None


def run_lockstep(
    problem: Problem,
    seeds: Sequence[int],
    runs: Sequence[int] | None = None,
    policy_paths: Sequence[str | None] | None = None,
    progress: Callable[[int], None] = _progress_noop,
    progress_every: int = 1000,
) -> list[dict[str, Any]]:
    """Independent learning runs, one per seed, advanced together; one result per seed, in order.

    Each result has the keys and values of :func:`~acrl_lfd.training.offline_learning.run_training`'s for the
    same run and seed; ``wall_seconds`` and ``test_wall_seconds`` are the batch's, shared by its runs
    (``batch`` says how many). ``progress`` is told simulated steps of all the runs together.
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
    preset = problem.preset
    coder = TileCoder.from_config(preset["tiles"])
    joints = len(problem.joints)
    width = batch * joints
    learners = ACRLGroup.for_coder(learner_settings(problem), coder, width, seed=seeds)
    data = problem.train_signals
    targets = np.tile(problem.train_targets, (1, batch))
    n = targets.shape[0]
    plant = batched_plant(problem, problem.train_targets, batch)
    total, window_steps, hold = problem.total_steps, problem.window_steps, problem.hold_steps
    n_windows = math.ceil(total / window_steps)
    window_error = np.zeros((n_windows, width))
    traj = min(problem.trajectory_steps, total)
    early = np.full((traj, width), np.nan)
    late = np.full((traj, width), np.nan)
    late_start = total - traj
    checkpoints = list(problem.checkpoints)
    test_errors: list[list[np.ndarray]] = [[] for _ in range(batch)]
    test_steps: list[int] = []
    test_at_limit: list[list[np.ndarray]] = [[] for _ in range(batch)]
    test_angles: np.ndarray | None = None
    test_wall = 0.0
    margin = problem.limit_guard["margin"] if problem.limit_guard is not None else 0.0

    def score_test(step: int) -> None:
        nonlocal test_angles, test_wall
        if problem.test_targets is None:
            return
        began = time.perf_counter()
        angles = play_policies(
            problem, coder, learners, seeds, problem.test_signals, problem.test_targets, problem.test_action
        )
        for b in range(batch):
            mine = angles[:, b * joints : (b + 1) * joints]
            test_errors[b].append(np.abs(problem.test_targets - mine).mean(axis=0))
            test_at_limit[b].append(at_limit_fraction(mine, problem.lower, problem.upper, margin))
        test_steps.append(step)
        test_angles = angles
        test_wall += time.perf_counter() - began

    if checkpoints and checkpoints[0] == 0:
        score_test(0)
        checkpoints.pop(0)
    next_check = checkpoints.pop(0) if checkpoints else -1

    # run_training's loop, with the batch axis
    observer = BatchedObserver(problem, coder, batch)
    features = observer.features
    update, act, advance = learners.update, learners.act, plant.advance
    positions = plant.positions
    command = make_command(problem, learners, batch)
    guard = None if command is None else command.guard
    window_at_limit = np.zeros((n_windows, width))  # fraction of each window's steps at a limit
    guard_steps = np.zeros(width, dtype=np.int64)  # steps the guard drove the joint
    rewards = np.empty(width)
    err_sum = np.zeros(width)
    actions = np.zeros(width)
    i = 0
    w = 0
    w_end = window_steps
    count = 0
    for k in range(total):
        reward(targets[i], positions, out=rewards)
        err_sum -= rewards
        count += 1
        x = features(data[i], positions)
        if k:
            update(rewards, x)
        else:
            learners.start(x)
        if k % hold == 0:
            actions = act()
        if k < traj:
            early[k] = positions
        if k >= late_start:
            late[k - late_start] = positions
        if guard is None:
            advance(actions)
        else:
            advance(command(positions, actions))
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
            progress(progress_every * batch)
    progress((total % progress_every) * batch)
    wall = time.perf_counter() - started

    sigma = learners.sigma
    results = []
    for b, (run, seed, path) in enumerate(zip(runs, seeds, paths)):
        mine = slice(b * joints, (b + 1) * joints)
        errors = np.array(test_errors[b]) if test_errors[b] else np.zeros((0, joints))
        if path is not None:
            metadata = dict(
                problem.metadata,
                preset=problem.preset_name,
                run=run,
                seed=seed,
                joints=problem.joints,
                code_version=code_version(),
                hash_seed=coder.hash_seed,
                simulated_minutes=total * problem.period / 60.0,
                final_test_error=errors[-1].tolist() if len(errors) else None,
            )
            Policy(metadata, coder, learners.member(b)).save(path)
        results.append(
            {
                "run": run,
                "seed": seed,
                "wall_seconds": wall,
                "test_wall_seconds": test_wall,
                "batch": batch,
                "steps": total,
                "window_error": window_error[:, mine].copy(),
                "test_error": errors,
                "test_steps": np.array(test_steps, dtype=np.int64),
                "window_at_limit": window_at_limit[:, mine].copy(),
                "test_at_limit": np.array(test_at_limit[b]) if test_at_limit[b] else np.zeros((0, joints)),
                "guard_seconds": guard_steps[mine] * problem.period,
                "test_angles": None if test_angles is None else test_angles[:, mine].copy(),
                "early_angles": early[:, mine].copy(),
                "late_angles": late[:, mine].copy(),
                "late_start": late_start,
                "final_sigma": sigma[mine].copy(),
                "policy_path": path,
            }
        )
    return results
