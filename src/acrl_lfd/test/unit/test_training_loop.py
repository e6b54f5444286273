"""The training loop: the numbers it gave before ``train`` and ``sweep`` shared it, and a batch of seeds in
lockstep giving each seed exactly what its run alone gives."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.training.loop import run_training
from acrl_lfd.training.plant import JointPlant
from acrl_lfd.training.problem import Problem

PERIOD = 0.04


def _curls(steps: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Normalized (s_1, theta_e, dtheta_e) rows and three joints' targets [rad] of a curl-like session."""
    rng = np.random.default_rng(seed)
    phase = 2.0 * math.pi * np.cumsum(1.0 + 0.05 * rng.standard_normal(steps)) * PERIOD / 4.0
    signals = np.stack(
        [0.5 + 0.3 * np.cos(phase) + 0.02 * rng.standard_normal(steps), 0.5 + 0.35 * np.sin(phase),
         0.5 + 0.35 * np.cos(phase)], axis=1)
    targets = np.stack(
        [0.6 * np.sin(phase + 0.3), 0.4 * np.sin(phase) - 0.1, 0.5 + 0.4 * np.cos(phase)], axis=1)
    return signals, targets


#: A limit guard that acts within a minute (the joints' upper limits are halved where it is used).
GUARD = {"enabled": True, "margin": 0.02, "dwell": 0.2, "retreat_speed": 0.5, "retreat_distance": 0.2,
         "long_at_limit": 0.1}


def _problem(preset: dict, minutes: float = 1.0, lag: float = 0.0, test_action: str = "mean",
             start: str = "target", guard: dict | None = None) -> Problem:
    train_signals, train_targets = _curls(900, 1)
    test_signals, test_targets = _curls(250, 2)
    total = round(minutes * 60.0 / PERIOD)
    upper = np.array([1.2, 1.0, 1.0]) * (0.5 if guard else 1.0)
    return Problem(
        preset_name=preset["name"], preset=preset, joints=["wrist_rotation", "wrist_flexion", "hand"],
        period=PERIOD, hold_steps=2, bound=2.0, lag=lag,
        lower=np.array([-1.2, -1.0, 0.0]), upper=upper,
        angle_lo=np.array([-1.2, -1.0, 0.0]), angle_span=np.array([2.4, 2.0, 1.0]),
        start=start, train_signals=train_signals, train_targets=train_targets,
        test_signals=test_signals, test_targets=test_targets, total_steps=total,
        window_steps=total // 4, checkpoints=[0, total // 2, total], trajectory_steps=100,
        test_action=test_action, metadata={"source": "synthetic"}, limit_guard=guard,
    )


def _policy_file(path: str) -> dict:
    """A policy file's arrays and metadata (the synthetic problem has none of the pipeline's settings,
    so the files are read as they are rather than through Policy.load)."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {key: data[key] for key in data.files}
    arrays["metadata"] = json.loads(str(arrays["metadata"]))
    return arrays


def _history_preset() -> dict:
    """A small study-2-like preset: three observations, unhashed, so that the history coder and the
    unrepeated feature path run."""
    preset = load_preset("study2")
    preset["name"] = "history3"
    preset["tiles"]["levels"] = [{"tilings": 8, "resolution": [4, 3, 4, 5]}]
    preset["tiles"]["history"] = 3
    return preset


def _scheduled_preset() -> dict:
    """Study 1 with step sizes that decay over the updates (the actor's only), fast enough to matter in a
    one-minute run."""
    preset = load_preset("study1")
    preset["name"] = "scheduled"
    preset["acrl"].update(alpha_mu=0.08, alpha_v=0.4, step_decay_updates=200, step_decay_floor=0.1,
                          step_decay_critic=False)
    return preset


CASES = {
    "study1": (load_preset("study1"), 0.0, "mean", "target", None),
    "lagged": (load_preset("study1"), 0.05, "sample", "center", None),
    "history3": (_history_preset(), 0.0, "mean", "target", None),
    "scheduled": (_scheduled_preset(), 0.0, "mean", "target", None),
    "guarded": (load_preset("study1"), 0.05, "sample", "center", GUARD),
}
RESULTS = ("window_error", "test_error", "test_angles", "early_angles", "late_angles", "final_sigma",
           "window_at_limit", "test_at_limit", "guard_seconds")
#: What the loop gave for seeds 4, 9, 2 (runs 0-2), recorded when training and the sweeps' batches still
#: ran two copies of it: per run, a digest of its RESULTS and one of its policy file's weights; and run 0's
#: final test error per joint.
PINNED = {
    "study1": ("97b3ce3962", "8f08c72d58", "ea9816f9c4", "9be128cb33", "7b4084df18", "862e92dc3d"),
    "lagged": ("43a86b55d3", "4fb9e092aa", "6f08a0a608", "742d77c6fd", "e387df7c93", "fa221464ef"),
    "history3": ("ee6c4d7b20", "79a6a8a453", "33c32520c0", "b998a238ef", "cc1c2ad025", "b10fa8f1f4"),
    "scheduled": ("2e43a72f55", "ac3b356232", "2820f51ee4", "a16b7ecb61", "6feea86288", "808935e1dc"),
    "guarded": ("b998225497", "ff84e4975f", "614c9d2164", "f599e9a206", "6b74472ffe", "38a7af2950"),
}
FINAL_TEST_ERROR = {
    "study1": [0.394645688995, 0.262621963712, 0.229255852796],
    "lagged": [0.661567221278, 0.454273417167, 0.292369838634],
    "history3": [0.392447922852, 0.229711680056, 0.266458689505],
    "scheduled": [0.344631782089, 0.19400080248, 0.20523144387],
    "guarded": [0.457315856301, 0.444654117683, 0.257844479022],
}


def _digest(arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a, dtype=np.float64)).tobytes())
    return h.hexdigest()[:10]


def _weights(path: str) -> list:
    with np.load(path, allow_pickle=False) as data:
        return [data[key] for key in sorted(data.files) if key != "metadata"]


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_loop_gives_the_pinned_numbers_and_each_seed_of_a_batch_its_run_alone(case, tmp_path):
    preset, lag, test_action, start, guard = CASES[case]
    problem = _problem(preset, lag=lag, test_action=test_action, start=start, guard=guard)
    seeds, runs = [4, 9, 2], [0, 1, 2]
    paths = [str(tmp_path / f"batch{r}.npz") for r in runs]
    batch = run_training(problem, seeds, runs, paths)
    digests = [(_digest([got[key] for key in RESULTS]), _digest(_weights(path)))
               for got, path in zip(batch, paths)]
    assert tuple(d for pair in digests for d in pair) == PINNED[case]
    assert [round(v, 12) for v in batch[0]["test_error"][-1]] == FINAL_TEST_ERROR[case]
    # every run of the batch is pinned above; the middle one (between two others' blocks) run alone too
    for run, seed, path, got in list(zip(runs, seeds, paths, batch))[1:2]:
        alone_path = str(tmp_path / f"alone{run}.npz")
        [alone] = run_training(problem, [seed], [run], [alone_path])
        assert got["run"] == run and got["seed"] == seed and got["batch"] == 3 and alone["batch"] == 1
        for key in (*RESULTS, "test_steps"):
            np.testing.assert_array_equal(got[key], alone[key], err_msg=key)
        assert got["steps"] == alone["steps"] and got["late_start"] == alone["late_start"]
        mine, theirs = _policy_file(path), _policy_file(alone_path)
        assert sorted(mine) == sorted(theirs)
        for key, value in theirs.items():
            if key != "metadata":
                np.testing.assert_array_equal(mine[key], value, err_msg=key)
        for key in ("learners", "tiles", "final_test_error", "seed", "run"):
            assert mine["metadata"][key] == theirs["metadata"][key]
    # the runs learned, and differently: the seeds are not one run copied
    assert not np.array_equal(batch[0]["window_error"], batch[1]["window_error"])
    assert (np.abs(_policy_file(paths[0])["hand/u_mu"]) > 0).any()


def test_a_group_with_one_seed_per_block_acts_as_separate_groups():
    coder = TileCoder.from_config(load_preset("study1")["tiles"])
    cfg = load_preset("study1")["acrl"]
    batch = ACRLGroup.for_coder(cfg, coder, 6, seed=[7, 8])
    alone = [ACRLGroup.for_coder(cfg, coder, 3, seed=s) for s in (7, 8)]
    rng = np.random.default_rng(0)
    x = coder.active_batch(rng.random((6, 4)))
    batch.start(x)
    for b, group in enumerate(alone):
        group.start(x[3 * b : 3 * b + 3])
    for _ in range(60):
        actions = batch.act()
        np.testing.assert_array_equal(actions, np.concatenate([g.act() for g in alone]))
        x = coder.active_batch(rng.random((6, 4)))
        rewards = -np.abs(actions)
        deltas = batch.update(rewards, x)
        for b, group in enumerate(alone):
            np.testing.assert_array_equal(deltas[3 * b : 3 * b + 3], group.update(rewards[3 * b : 3 * b + 3],
                                                                                  x[3 * b : 3 * b + 3]))
    for b, group in enumerate(alone):
        member = batch.member(b)
        assert member.learners == 3 and member.seed == group.seed
        for key, value in group.state_dict().items():
            np.testing.assert_array_equal(member.state_dict()[key], value)
    with pytest.raises(ValueError, match="equal blocks"):
        ACRLGroup.for_coder(cfg, coder, 6, seed=[1, 2, 3, 4])
    with pytest.raises(ValueError, match="one seed per block"):
        alone[0].member(0)


def test_a_plant_of_a_batch_moves_every_joint_as_its_own_plant_does():
    lower, upper = [-1.0, 0.0, -0.5], [1.0, 1.0, 0.5]
    for lag in (0.0, 0.08):
        singles = [JointPlant(lower, upper, PERIOD, 2.0, lag) for _ in range(2)]
        batched = JointPlant(lower * 2, upper * 2, PERIOD, 2.0, lag)
        start = [0.9, 0.1, -0.4, -0.9, 0.9, 0.4]
        batched.reset(start)
        for b, plant in enumerate(singles):
            plant.reset(start[3 * b : 3 * b + 3])
        rng = np.random.default_rng(3)
        for _ in range(300):
            command = rng.normal(0.0, 2.5, 6)
            command[rng.random(6) < 0.02] = np.nan
            got = batched.advance(command)
            want = np.concatenate([p.advance(command[3 * b : 3 * b + 3]) for b, p in enumerate(singles)])
            np.testing.assert_array_equal(got, want)
            np.testing.assert_array_equal(batched.velocities,
                                          np.concatenate([p.velocities for p in singles]))
        assert (got >= np.array(lower * 2)).all() and (got <= np.array(upper * 2)).all()


def test_the_loop_refuses_mismatched_arguments():
    problem = _problem(load_preset("study1"), minutes=0.1)
    with pytest.raises(ValueError, match="at least one seed"):
        run_training(problem, [])
    with pytest.raises(ValueError, match="one entry per seed"):
        run_training(problem, [1, 2], runs=[0])
