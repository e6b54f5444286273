"""The live learner and the deployed policy: the same step as training, their inputs, their safety."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from acrl_lfd.agent.features import EmgDifferential, Normalizer
from acrl_lfd.agent.learner_step import LearnerStep, bounded_command
from acrl_lfd.agent.policy import Policy, PolicyError
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.config import load_config, merge
from acrl_lfd.demonstrations.dataset import Dataset
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.runtime.live_inputs import LiveInputs
from acrl_lfd.runtime.live_policy import (
    JointSafety,
    LivePolicy,
    fresh_policy,
    load_checked_policy,
    policy_mismatches,
)
from acrl_lfd.staleness import checked_stale_timeout
from acrl_lfd.training import loop
from acrl_lfd.training.plant import JointPlant
from acrl_lfd.training.problem import build_problem

STEPS = 400


@pytest.fixture(scope="module")
def setup():
    config = load_config("lfd.yaml", None, {"training": {"duration_minutes": STEPS * 0.04 / 60.0,
                                                          "test_checkpoints": 0, "trajectory_seconds": 60.0}})
    joints = config["learned_joints"]
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *joints])
    return config, limits


def synthetic_dataset(config, limits, n=STEPS, seed=0):
    """A demonstration with every signal moving, some targets beyond the limits (the joints meet them)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.04
    joints = config["learned_joints"]
    lo = np.array([limits[j][0] for j in joints])
    hi = np.array([limits[j][1] for j in joints])
    phase = 2 * np.pi * t[:, None] / 3.0 + np.arange(len(joints))
    targets = 0.5 * (lo + hi) + 0.6 * (hi - lo) * np.sin(phase)
    return Dataset(
        period=0.04, joints=list(joints), time=t,
        emg_differential=4e-4 * np.sin(2 * np.pi * t / 3.0) + 5e-5 * rng.standard_normal(n),
        elbow_angle=0.8 + 0.5 * np.sin(2 * np.pi * t / 3.0),
        elbow_velocity=0.5 * 2 * np.pi / 3.0 * np.cos(2 * np.pi * t / 3.0),
        targets=targets, emg=EmgDifferential.from_config(config).settings(),
    )


class Recording(LearnerStep):
    """The step, noting what every call did."""

    def __call__(self, row, angles, targets):
        out = super().__call__(row, angles, targets)
        self.log = getattr(self, "log", [])
        self.log.append((out.copy(), np.array(self.td_error, dtype=float).copy(), self.rewards.copy()))
        return out


def test_the_online_learner_makes_exactly_the_updates_of_training(setup, monkeypatch, tmp_path):
    config, limits = setup
    data = synthetic_dataset(config, limits)
    normalizer = Normalizer.from_config(config, limits)
    problem = build_problem(config, "study1", load_preset("study1"), data, None, normalizer,
                                             limits)
    made = []
    monkeypatch.setattr(loop, "LearnerStep", lambda *a, **k: made.append(Recording(*a, **k))
                        or made[-1])
    path = str(tmp_path / "offline.npz")
    [result] = loop.run_training(problem, [5], [0], [path])
    offline = made[0].log
    assert len(offline) == STEPS

    # The same demonstration, live: signals as they would arrive, the joints on a plant like training's,
    # the commands that reach the joints sent back to it.
    live = LivePolicy(fresh_policy(config, "study1", limits, seed=5), config, limits, learn=True,
                      stale_timeout=1.0, limit_margin=0.0)
    plant = JointPlant(problem.lower, problem.upper, 0.04, problem.bound)
    plant.reset(data.targets[0])
    logs, angles = [], []
    for k in range(STEPS):
        now = k * 0.04
        inputs = live.inputs
        inputs.emg_differential = float(data.emg_differential[k])
        inputs.arrived["emg"] = now
        inputs.on_joint_states(["elbow_flexion", *data.joints], [data.elbow_angle[k], *plant.positions],
                               [data.elbow_velocity[k], 0.0, 0.0, 0.0], now)
        inputs.on_targets(data.joints, data.targets[k], now)
        angles.append(list(plant.positions))
        tick = live.tick(now)
        assert tick.active
        logs.append((np.array(live.step.commands), np.array(live.step.td_error, dtype=float), tick))
        plant.advance(tick.commands)

    for k, ((command, td, rewards), (live_command, live_td, tick)) in enumerate(zip(offline, logs)):
        np.testing.assert_array_equal(command, live_command, err_msg=f"action at step {k}")
        np.testing.assert_array_equal(td, live_td, err_msg=f"TD error at step {k}")
        np.testing.assert_array_equal(rewards, tick.stepped["reward"], err_msg=f"reward at step {k}")
    np.testing.assert_array_equal(result["early_angles"], np.array(angles))
    trained = Policy.load(path).learners.state_dict()
    for key, value in live.policy.learners.state_dict().items():
        np.testing.assert_array_equal(trained[key], value, err_msg=key)
    assert np.abs(trained["u_mu"]).sum() > 0 and np.abs(np.array([t for _, t, _ in offline])).max() > 0
    # and the online learner's file is a policy like training's
    live_path = str(tmp_path / "online.npz")
    live.policy_to_save().save(live_path)
    again = load_checked_policy(live_path, config, limits)
    assert again.metadata["online_updates"] == STEPS
    assert again.metadata["simulated_minutes"] == pytest.approx(STEPS * 0.04 / 60.0)


def test_deployed_policy_takes_the_mean_action_play_policy_takes(setup, tmp_path):
    config, limits = setup
    data = synthetic_dataset(config, limits, seed=1)
    normalizer = Normalizer.from_config(config, limits)
    problem = build_problem(config, "study1", load_preset("study1"), data, data, normalizer,
                                             limits)
    path = str(tmp_path / "p.npz")
    loop.run_training(problem, [2], [0], [path])
    policy = Policy.load(path)
    expected = loop.play_policy(problem, policy.coder, policy.learners, problem.test_signals,
                                            problem.test_targets)
    live = LivePolicy(load_checked_policy(path, config, limits), config, limits, learn=False,
                      stale_timeout=1.0, limit_margin=0.0)
    plant = JointPlant(problem.lower, problem.upper, 0.04, problem.bound)
    plant.reset(data.targets[0])
    for k in range(STEPS):
        np.testing.assert_array_equal(plant.positions, expected[k], err_msg=f"step {k}")
        live.inputs.emg_differential = float(data.emg_differential[k])
        live.inputs.arrived["emg"] = k * 0.04
        live.inputs.on_joint_states(["elbow_flexion", *data.joints], [data.elbow_angle[k], *plant.positions],
                                    [data.elbow_velocity[k]] * 4, k * 0.04)
        plant.advance(live.tick(k * 0.04).commands)  # no targets needed when not learning


def test_a_stale_input_or_disabling_gives_zero_velocity_and_a_new_episode(setup):
    config, limits = setup
    live = LivePolicy(fresh_policy(config, "study1", limits), config, limits, learn=True, stale_timeout=0.3,
                      limit_margin=0.02)
    joints = live.joints

    def feed(now, emg=True, targets=True):
        if emg:
            live.inputs.emg_differential, live.inputs.arrived["emg"] = 1e-4, now
        live.inputs.on_joint_states(["elbow_flexion", *joints], [0.5, 0.0, 0.0, 0.5], [0.0] * 4, now)
        if targets:
            live.inputs.on_targets(joints, [0.3, -0.2, 0.6], now)

    first = live.tick(0.0)
    assert not first.active and first.reason == "stale: emg, joint_states, targets"
    feed(0.0)
    assert live.tick(0.04).active and live.step.updates == 1
    assert live.tick(0.08).active and live.step.updates == 2
    tick = live.tick(0.4)  # nothing new for 0.4 s
    assert not tick.active and (tick.commands == 0).all()
    assert tick.reason == "stale: emg, joint_states, targets"
    assert live.statuses(0.4, "x")[0].level == 3  # STALE
    feed(0.5, emg=False)
    assert live.tick(0.5).reason == "stale: emg"
    feed(0.6)
    assert live.tick(0.6).active and live.step.updates == 1  # a new episode: start(), no update across it
    live.set_enabled(False)
    tick = live.tick(0.64)
    assert not tick.active and tick.reason == "disabled" and (tick.commands == 0).all()
    live.set_enabled(True)
    assert live.tick(0.68).active and live.step.updates == 1
    frozen = LivePolicy(fresh_policy(config, "study1", limits), config, limits, learn=False,
                        stale_timeout=0.3, limit_margin=0.02)
    frozen.inputs.emg_differential, frozen.inputs.arrived["emg"] = 1e-4, 0.0
    frozen.inputs.on_joint_states(["elbow_flexion", *joints], [0.5, 0.0, 0.0, 0.5], [0.0] * 4, 0.0)
    assert frozen.tick(0.1).active  # a deployed policy needs no targets


def test_joint_safety_bounds_velocity_and_never_pushes_past_a_limit():
    safety = JointSafety([-1.0, -1.0, 0.0], [1.0, 1.0, 1.0], bound=2.0, margin=0.05)
    out = safety([5.0, -5.0, math.nan], [0.0, 0.0, 0.5])
    assert out.tolist() == [2.0, -2.0, 0.0]
    out = safety([1.0, -1.0, -0.5], [0.96, -0.97, 0.01])  # outward at each limit: stopped
    assert out.tolist() == [0.0, 0.0, 0.0]
    out = safety([-1.0, 1.0, 0.5], [1.2, -0.97, 0.01])  # back into the range: allowed
    assert out.tolist() == [-1.0, 1.0, 0.5]
    assert bounded_command([math.inf, -3.0, 1.0], 2.0).tolist() == [0.0, -2.0, 1.0]


def test_a_policy_that_does_not_match_the_configuration_is_refused_with_every_difference(setup, tmp_path):
    config, limits = setup
    good = fresh_policy(config, "study1", limits)
    path = str(tmp_path / "good.npz")
    good.save(path)
    assert load_checked_policy(path, config, limits).joints == config["learned_joints"]
    assert policy_mismatches(Policy.load(path).metadata, config, limits, load_preset("study1")) == []

    other = merge(config, {"normalization": {"emg_differential": [-0.001, 0.001]},
                           "plant": {"action_period": 0.12}})
    with pytest.raises(PolicyError) as refused:
        load_checked_policy(path, other, limits)
    message = str(refused.value)
    assert path in message and "does not match the configuration" in message
    assert "normalization.emg_differential" in message and "plant.action_period" in message

    fewer = merge(config, {"learned_joints": ["wrist_rotation", "hand"]})
    with pytest.raises(PolicyError, match="joints: the policy drives"):
        load_checked_policy(path, fewer, limits)
    moved = dict(limits, hand=(limits["hand"][0], limits["hand"][1] - 0.2))
    with pytest.raises(PolicyError, match=r"joint_limits\.hand"):
        load_checked_policy(path, config, moved)
    meta = copy.deepcopy(Policy.load(path).metadata)
    meta["emg"]["biceps_sensors"] = [9]
    assert any(p.startswith("emg:") for p in policy_mismatches(meta, config, limits))
    study2 = fresh_policy(config, "study2", limits)
    problems = policy_mismatches(
        dict(study2.metadata, tiles=study2.coder.config()), config, limits, load_preset("study1"))
    assert len(problems) == 1 and problems[0].startswith("tiles:")


def test_live_inputs_smooth_emg_batches_as_the_offline_pipeline_does(setup):
    config, limits = setup
    emg = EmgDifferential.from_config(config)
    inputs = LiveInputs(EmgDifferential.from_config(config), Normalizer.from_config(config, limits),
                        config["elbow_joint"], config["learned_joints"])
    sensors = [1, 2, 3, 4, 5, 6, 7, 8]
    rng = np.random.default_rng(3)
    raw = rng.standard_normal((270, len(sensors))) * 1e-4
    for start in range(0, 270, 27):  # 13.5 ms Trigno frames
        inputs.on_emg(sensors, raw[start:start + 27].ravel().tolist(), 27, start / 2000.0)
    columns = emg.columns(sensors)
    smoothed = emg.smooth(raw[:, columns])
    expected = emg.differential(smoothed)[-1]
    assert inputs.emg_differential == pytest.approx(expected, rel=1e-12)
    # what /lfd/emg_features carries: each muscle's smoothed |x|, their difference, and the same on [0, 1]
    values, normalized = inputs.emg_features()
    biceps = len(emg.biceps)
    mav = [smoothed[-1, :biceps].mean(), smoothed[-1, biceps:].mean()]
    assert values[:2] == pytest.approx(mav, rel=1e-12)
    assert values[2] == inputs.emg_differential
    lo, hi = config["normalization"]["emg_differential"]
    assert normalized[2] == pytest.approx((values[2] - lo) / (hi - lo))
    assert normalized[:2] == pytest.approx([min(v / hi, 1.0) for v in values[:2]])
    assert not inputs.on_emg(sensors, [0.0] * 5, 27, 1.0)  # wrong size: refused, nothing changes
    assert not inputs.on_emg([1, 2], [0.0] * 54, 27, 1.0)  # lacks the sensors the policy needs
    assert inputs.emg_features()[0] == values
    inputs.on_joint_states(["elbow_flexion"], [0.2], [0.0], 1.0)  # lacks the learned joints
    inputs.on_targets(config["learned_joints"], [0.0, math.nan, 0.0], 1.0)
    assert inputs.rejected == {"emg": 2, "joint_states": 1, "targets": 1}
    assert inputs.arrived["emg"] == pytest.approx(243 / 2000.0)
    assert inputs.stale(1.0, 0.3) == ["emg", "joint_states", "targets"]
    names = ["hand", "wrist_flexion", "wrist_rotation", "elbow_flexion"]
    # no velocity field: differentiated (0 for the first message)
    inputs.on_joint_states(names, [0.5, 0.1, -0.1, 0.9], [], 1.0)
    inputs.on_joint_states(names, [0.5, 0.1, -0.1, 1.0], [], 1.1)
    assert inputs.angles == [-0.1, 0.1, 0.5] and inputs.elbow_velocity == pytest.approx(1.0)


def test_every_command_of_the_step_goes_through_its_command_function(setup):
    config, limits = setup
    seen = []

    def guard(angles, actions):
        seen.append((list(angles), np.array(actions)))
        return np.zeros(len(actions))

    live = LivePolicy(fresh_policy(config, "study1", limits), config, limits, learn=True, stale_timeout=1.0,
                      limit_margin=0.0, command=guard)
    joints = live.joints
    for k in range(5):
        live.inputs.emg_differential, live.inputs.arrived["emg"] = 1e-4, k * 0.04
        live.inputs.on_joint_states(["elbow_flexion", *joints], [0.5, 0.1 * k, 0.0, 0.5], [0.0] * 4, k * 0.04)
        live.inputs.on_targets(joints, [0.3, -0.2, 0.6], k * 0.04)
        assert (live.tick(k * 0.04).commands == 0).all()
    assert len(seen) == 5 and seen[3][0][0] == pytest.approx(0.3)
    assert np.abs(seen[0][1]).max() > 0  # the learners' own (unguarded) samples reach the guard


def test_play_policy_can_start_the_joints_where_an_arm_had_them(setup):
    config, limits = setup
    data = synthetic_dataset(config, limits, n=20)
    problem = build_problem(config, "study1", load_preset("study1"), data, data,
                                             Normalizer.from_config(config, limits), limits)
    policy = fresh_policy(config, "study1", limits)
    angles = loop.play_policy(problem, policy.coder, policy.learners, problem.test_signals,
                                          problem.test_targets, start=[0.1, 0.2, 0.3])
    np.testing.assert_array_equal(angles[0], [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(angles[-1], [0.1, 0.2, 0.3])  # an untrained mean action is 0: no move


def test_a_new_episode_of_the_step_resets_its_command(setup):
    config, limits = setup

    class Guard:
        resets = 0

        def __call__(self, angles, actions):
            return np.zeros(len(actions))

        def reset(self):
            self.resets += 1

    command = Guard()
    live = LivePolicy(fresh_policy(config, "study1", limits), config, limits, learn=True, stale_timeout=1.0,
                      limit_margin=0.0, command=command)
    live.step.restart()
    assert command.resets == 1


@pytest.mark.parametrize("timeout", [0.0, -1.0, float("nan"), float("inf"), "soon"])
def test_a_stale_timeout_that_is_not_a_positive_time_is_refused(setup, timeout):
    config, limits = setup
    with pytest.raises(ValueError, match="stale_timeout must be a number of seconds > 0"):
        LivePolicy(fresh_policy(config, "study1", limits), config, limits, learn=False,
                   stale_timeout=timeout, limit_margin=0.02)
    with pytest.raises(ValueError, match="stale_timeout must be"):
        checked_stale_timeout(timeout)
