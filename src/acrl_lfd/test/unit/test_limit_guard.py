"""The limit guard: no policy can hold a joint against its limit; time at a limit is in the metrics."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from acrl_lfd.agent.features import Normalizer
from acrl_lfd.agent.limit_guard import GuardedCommand, LimitGuard, at_limit_fraction
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.dataset import Dataset
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.scoring.reporting import time_at_limit
from acrl_lfd.training.plant import JointPlant
from acrl_lfd.training.problem import build_problem, learner_settings
from bento_common.validation import ConfigError

PERIOD = 0.04
LOWER, UPPER = [-1.5, -1.0], [1.5, 1.0]


def guard(**overrides) -> LimitGuard:
    settings = dict(margin=0.02, dwell=1.0, retreat_speed=0.5, retreat_distance=0.2)
    settings.update(overrides)
    return LimitGuard(LOWER, UPPER, PERIOD, **settings)


def drive(commands, guarded: LimitGuard | None, steps: int):
    """Angles (steps, 2) of a plant driven by a constant command, through the guard or not."""
    plant = JointPlant(LOWER, UPPER, PERIOD, bound=2.0)
    plant.reset([0.0, 0.0])
    angles = np.empty((steps, 2))
    for k in range(steps):
        angles[k] = plant.positions
        sent = commands if guarded is None else guarded.apply(plant.positions, commands)
        plant.advance(sent)
    return angles


def longest_run(mask: np.ndarray) -> int:
    best = run = 0
    for value in mask:
        run = run + 1 if value else 0
        best = max(best, run)
    return best


def test_a_policy_pushing_outward_cannot_hold_a_joint_at_its_limit():
    steps = 1500  # 60 s
    unguarded = drive([2.0, -2.0], None, steps)
    assert at_limit_fraction(unguarded[-1000:], LOWER, UPPER, 0.02).tolist() == [1.0, 1.0]
    g = guard()
    angles = drive([2.0, -2.0], g, steps)
    at_limit = (angles >= np.array(UPPER) - 0.02) | (angles <= np.array(LOWER) + 0.02)
    for j in range(2):
        # never longer at the limit than the dwell (plus the step that reaches it)
        assert longest_run(at_limit[:, j]) <= math.ceil(1.0 / PERIOD) + 1
        # and each time it is moved back by the retreat distance
        inside = angles[300:, j]
        assert inside.min() <= UPPER[0] - 0.2 if j == 0 else inside.max() >= LOWER[1] + 0.2
    fraction = at_limit_fraction(angles[-1000:], LOWER, UPPER, 0.02)
    # pushing for the dwell (1 s) then 0.4 s back and 0.1 s forward again: under 3/4 of the time
    assert np.all(fraction < 0.75) and np.all(fraction > 0.3)


def test_commands_that_do_not_push_against_a_limit_pass_unchanged():
    g = guard()
    np.testing.assert_array_equal(g.apply([0.0, 0.5], [1.7, -2.0]), [1.7, -2.0])
    # at the upper limit of joint 0 and the lower limit of joint 1: inward moves and rest pass
    np.testing.assert_array_equal(g.apply([1.5, -1.0], [-0.3, 0.0]), [-0.3, 0.0])
    assert not g.taken.any() and g.at_limit.tolist() == [True, True]
    # outward moves there are not passed on, and until the dwell the guard does not drive the joint
    for _ in range(math.ceil(1.0 / PERIOD) - 1):
        np.testing.assert_array_equal(g.apply([1.5, -1.0], [2.0, -0.1]), [0.0, 0.0])
        assert not g.taken.any()
    # a pause in the pushing starts the count again
    g.apply([1.5, -1.0], [0.0, 0.0])
    np.testing.assert_array_equal(g.apply([1.5, -1.0], [2.0, -0.1]), [0.0, 0.0])
    assert not g.taken.any()
    # non-finite commands become rest
    np.testing.assert_array_equal(g.apply([0.0, 0.0], [math.nan, math.inf]), [0.0, 0.0])


def test_after_the_dwell_the_guard_moves_the_joint_back_and_then_returns_it():
    g = guard()
    for _ in range(math.ceil(1.0 / PERIOD)):
        sent = g.apply([1.5, -1.0], [2.0, -2.0])
    np.testing.assert_array_equal(sent, [-0.5, 0.5])
    assert g.taken.tolist() == [True, True]
    # the move back goes on whatever the policy asks, until retreat_distance inside the limit
    np.testing.assert_array_equal(g.apply([1.40, -0.90], [2.0, -2.0]), [-0.5, 0.5])
    np.testing.assert_array_equal(g.apply([1.27, -0.77], [2.0, -2.0]), [2.0, -2.0])
    assert not g.taken.any()


def test_a_disabled_guard_only_measures():
    g = guard(enabled=False)
    for _ in range(100):
        np.testing.assert_array_equal(g.apply([1.5, -1.0], [2.0, -2.0]), [2.0, -2.0])
    assert g.at_limit.tolist() == [True, True] and not g.taken.any()


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"margin": 0.0}, "margin must be"),
        ({"dwell": math.nan}, "dwell must be"),
        ({"retreat_distance": 1.0}, "less than half"),
    ],
)
def test_bad_settings_are_refused(overrides, message):
    with pytest.raises(ValueError, match=message):
        guard(**overrides)
    with pytest.raises(ValueError, match=r"upper > lower"):
        LimitGuard([1.0], [0.0], PERIOD, 0.02, 1.0, 0.5, 0.2)


def test_the_guard_comes_from_lfd_yaml_and_its_settings_are_checked():
    config = load_config("lfd.yaml")
    g = LimitGuard.from_config(config["plant"], LOWER, UPPER)
    assert g.enabled and g.dwell == config["plant"]["limit_guard"]["dwell"]
    with pytest.raises(ConfigError, match=r"limit_guard\.margin"):
        load_config("lfd.yaml", override={"plant": {"limit_guard": {"margin": -1.0}}})


def test_a_stored_policy_gets_the_guard_of_its_joints():
    plant = load_config("lfd.yaml")["plant"]
    limits = {"hand": [-0.2, 1.2], "wrist_rotation": [-1.5, 1.5]}
    metadata = {"config": {"plant": plant}, "joint_limits": limits}
    policy = SimpleNamespace(metadata=metadata, joints=["wrist_rotation", "hand"])
    g = LimitGuard.for_policy(policy)
    assert g.lower.tolist() == [-1.5, -0.2] and g.upper.tolist() == [1.5, 1.2] and g.enabled
    # a policy trained before the guard existed gets the package's settings
    older = {k: v for k, v in plant.items() if k != "limit_guard"}
    metadata["config"]["plant"] = older
    assert LimitGuard.for_policy(policy).dwell == plant["limit_guard"]["dwell"]
    off = dict(plant, limit_guard=dict(plant["limit_guard"], enabled=False))
    assert not LimitGuard.for_policy(policy, off).enabled


class _Recorder:
    def __init__(self):
        self.held = []

    def hold(self, actions):
        self.held.append(np.array(actions))


def test_a_learner_is_told_the_action_the_guard_took():
    learners = _Recorder()
    command = GuardedCommand(guard(), bound=2.0, learners=learners)
    assert command([0.0, 0.0], [3.0, -1.0]).tolist() == [2.0, -1.0]
    assert learners.held == []  # bounding is the plant's; the learner keeps its sample
    for _ in range(math.ceil(1.0 / PERIOD)):
        sent = command([1.5, 0.0], [3.0, -1.0])
    assert sent.tolist() == [-0.5, -1.0]
    np.testing.assert_array_equal(learners.held[-1], [-0.5, -1.0])
    # the step after the guard lets go gives the learner its own sample back
    command([1.2, 0.0], [3.0, -1.0])
    np.testing.assert_array_equal(learners.held[-1], [3.0, -1.0])
    count = len(learners.held)
    command([1.0, 0.0], [3.0, -1.0])
    assert len(learners.held) == count


def _pinned_learning(guarded: bool, steps: int = 6000, seed: int = 0):
    """A learner whose mean starts far outward (+4 rad/s, sigma 0.3) at a joint with its target at 0."""
    coder = TileCoder(1, [(8, 8)], memory_size=None)
    learners = ACRLGroup(1, coder.size, 0.1 / coder.num_active, 0.02 / coder.num_active,
                         0.005 / coder.num_active, 0.96, 0.7, seed=seed, repeats=False)
    weights = learners.state_dict()
    weights["u_mu"][0, coder.bias_index] = 4.0
    weights["u_sigma"][0, coder.bias_index] = math.log(0.3)
    learners = ACRLGroup.from_arrays(learners.config(), weights, seed=seed)
    plant = JointPlant([-1.5], [1.5], PERIOD, bound=2.0)
    plant.reset([0.0])
    g = LimitGuard([-1.5], [1.5], PERIOD, 0.02, 1.0, 0.5, 0.2, enabled=guarded)
    command = GuardedCommand(g, 2.0, learners)
    at_limit = np.zeros(steps, dtype=bool)
    state = lambda: coder.active_batch([[(plant.positions[0] + 1.5) / 3.0]])  # noqa: E731
    learners.start(state())
    actions = learners.act()
    for k in range(steps):
        plant.advance(command(plant.positions, actions))
        at_limit[k] = g.at_limit[0]
        learners.update([-abs(plant.positions[0])], state())
        if k % 2:
            actions = learners.act()
    mu_at_limit = learners.policy(coder.active_batch([[1.0]]))[0][0]
    return at_limit, mu_at_limit


def test_without_the_guard_a_pinned_policy_stays_pinned_and_with_it_learns_to_leave():
    at_limit, mu = _pinned_learning(guarded=False)
    assert at_limit[-2000:].mean() == 1.0 and mu > 2.0  # every action clipped the same: nothing to learn
    at_limit, mu = _pinned_learning(guarded=True)
    assert at_limit[-2000:].mean() < 0.05 and mu < 0.0  # the guard's moves back taught the mean to go in


def test_time_at_limit_names_the_runs_whose_joint_sat_at_a_limit():
    joints = ["a", "b"]
    windows = np.zeros((3, 4, 2))
    windows[1, -1, 0] = 0.8  # run 1, joint a: most of the last window at a limit
    results = [
        {"run": r, "seed": 10 + r, "window_at_limit": windows[r], "test_at_limit": np.array([[0.0, 0.0]]),
         "guard_seconds": np.array([0.0, 1.5 * r])}
        for r in range(3)
    ]
    results[2]["test_at_limit"] = np.array([[0.0, 0.0], [0.0, 0.5]])  # run 2, joint b: the final test
    report = time_at_limit(joints, windows, results, long_at_limit=0.1)
    assert report["long_runs"] == [
        {"run": 1, "seed": 11, "joint": "a", "last_window": 0.8, "test": 0.0},
        {"run": 2, "seed": 12, "joint": "b", "last_window": 0.0, "test": 0.5},
    ]
    assert report["joints"]["a"]["last_window_max"] == 0.8
    assert report["joints"]["a"]["training_max"] == pytest.approx(0.2)
    assert report["joints"]["b"]["test_max"] == 0.5
    assert report["joints"]["b"]["guard_seconds_per_run"] == [0.0, 1.5, 3.0]
    np.testing.assert_allclose(at_limit_fraction(np.array([[1.49, 0.0], [0.0, -0.99], [0.0, 0.0]]),
                                                 LOWER, UPPER, 0.02), [1 / 3, 1 / 3])


def _problem(override):
    config = load_config("lfd.yaml", override=override)
    joints = config["learned_joints"]
    n = 50
    data = Dataset(0.04, joints, np.arange(n) * 0.04, np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((n, 3)))
    limits = {"elbow_flexion": [-1.0, 1.0], **{j: [-1.5, 1.5] for j in joints}}
    normalizer = Normalizer.from_config(config, limits)
    return build_problem(config, "study2", load_preset("study2"), data, None, normalizer, limits)


def test_the_policy_deviation_is_capped_by_the_plant_not_the_preset():
    problem = _problem({})
    assert problem.policy_sigma_max == 2.0
    assert learner_settings(problem)["sigma_max"] == 2.0
    assert problem.preset["acrl"]["sigma_max"] == 1000.0  # the preset itself is the thesis's
    assert learner_settings(_problem({"plant": {"policy_sigma_max": 5000.0}}))["sigma_max"] == 1000.0


def test_non_finite_actions_are_sent_as_rest_and_large_ones_bounded():
    command = GuardedCommand(guard(), bound=2.0)
    assert command([0.0, 0.0], [math.inf, -math.inf]).tolist() == [0.0, 0.0]
    assert command([0.0, 0.0], [math.nan, -7.0]).tolist() == [0.0, -2.0]


def test_a_new_episode_starts_the_guard_afresh():
    command = GuardedCommand(guard(), bound=2.0, learners=_Recorder())
    dwell = math.ceil(1.0 / PERIOD)
    for _ in range(dwell - 1):
        assert command([1.5, 0.0], [2.0, 0.0]).tolist() == [0.0, 0.0]
    command.reset()  # e.g. after a pause, during which something else may have moved the arm
    assert command([1.5, 0.0], [2.0, 0.0]).tolist() == [0.0, 0.0]  # counting from one again
    assert not command.guard.taken.any()
    for _ in range(dwell - 1):
        sent = command([1.5, 0.0], [2.0, 0.0])
    assert sent.tolist() == [-0.5, 0.0]  # the dwell, counted from the reset, ends in the move back


def test_a_batch_of_joints_is_guarded_as_each_block_alone():
    """Seeds in lockstep pass all their joints through one guard: each block must fare as it would alone,
    through pushes, dwells, moves back and non-finite commands alike."""
    blocks, rng = 4, np.random.default_rng(3)
    batched = LimitGuard(LOWER * blocks, UPPER * blocks, PERIOD, 0.02, 1.0, 0.5, 0.2)
    alone = [guard() for _ in range(blocks)]
    positions = np.zeros(2 * blocks)
    retreats = 0
    for k in range(600):
        if k % 150 == 0:  # each block drifts one way for a while, so it reaches a limit and pushes there
            drift = np.repeat(rng.choice([-1.0, 1.0], blocks), 2)
        commands = drift + rng.normal(0.0, 1.0, 2 * blocks)
        commands[rng.random(2 * blocks) < 0.02] = math.nan
        sent = batched.apply(positions, commands)
        for b, single in enumerate(alone):
            mine = slice(2 * b, 2 * b + 2)
            assert sent[mine].tolist() == single.apply(positions[mine], commands[mine]).tolist()
            assert batched.taken[mine].tolist() == single.taken.tolist()
            assert batched.at_limit[mine].tolist() == single.at_limit.tolist()
        retreats += int(batched.taken.sum())
        positions = np.clip(positions + sent * PERIOD, LOWER * blocks, UPPER * blocks)
    assert retreats > 0  # the walk did reach the limits long enough for the guard to move joints back
