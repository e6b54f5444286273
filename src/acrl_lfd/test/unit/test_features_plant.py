"""EMG features, normalization, reward, the reactive baseline and the simulated joint plant."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from acrl_lfd.agent.features import (
    EmgDifferential,
    Normalizer,
    reactive_command,
    reactive_trajectory,
    reward,
)
from acrl_lfd.agent.learner_step import hold_steps
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.config import load_config, package_config_path
from acrl_lfd.subject.virtual_subject import VirtualSubject
from acrl_lfd.training.plant import JointPlant
from bento_common.validation import ConfigError
from bento_teleop.mapping.emg_mapping import DEFAULT_TAU


def test_emg_features_smooth_with_the_thesis_tau_and_difference_the_muscles():
    features = EmgDifferential([1, 2], [3, 4], {"type": "exponential", "tau": DEFAULT_TAU})
    rng = np.random.default_rng(0)
    raw = rng.standard_normal((500, 4)) * np.array([2e-4, 2e-4, 5e-5, 5e-5])
    smoothed = features.smooth(raw)
    expected = np.zeros(4)
    for row in raw:  # s = (1 - tau) s + tau |x|, sample by sample
        expected = (1 - DEFAULT_TAU) * expected + DEFAULT_TAU * np.abs(row)
    np.testing.assert_allclose(smoothed[-1], expected, rtol=1e-10)
    diff = features.differential(smoothed)
    np.testing.assert_allclose(diff, smoothed[:, :2].mean(axis=1) - smoothed[:, 2:].mean(axis=1))
    assert diff[-1] > 0  # the biceps is the stronger signal here
    assert list(features.columns([4, 3, 2, 1, 5])) == [3, 2, 1, 0]
    with pytest.raises(ValueError, match="no column for sensors"):
        features.columns([1, 2, 3])


def _bento_trigno():
    path = package_config_path("bento_teleop", "bento_trigno.yaml")
    with open(path) as stream:
        return path, yaml.safe_load(stream)


def test_the_emg_filter_and_placement_are_the_proportional_controls_own():
    """The learner's EMG features come from the elbow control's own file: nothing to keep equal."""
    config = load_config("lfd.yaml")
    features = EmgDifferential.from_config(config)
    path, mapping = _bento_trigno()
    sensor = {c["name"]: c["sensor"] for c in mapping["channels"]}
    (elbow,) = [g for g in mapping["groups"] if any(j["name"] == config["elbow_joint"] for j in g["joints"])]
    assert features.biceps == [sensor[n] for n in elbow["positive"]] == [1, 2]
    assert features.triceps == [sensor[n] for n in elbow["negative"]] == [3, 4]
    assert features.filter_spec == mapping["filter"] == {"type": "exponential", "tau": DEFAULT_TAU}
    # the virtual subject drives the elbow with the same file
    assert VirtualSubject(load_config("subject.yaml"), config).control_path == path


def test_the_emg_features_follow_a_changed_mapping(tmp_path):
    """Re-placing the electrodes or re-tuning the filter for the elbow changes what the learner sees."""
    path, mapping = _bento_trigno()
    mapping["filter"] = {"type": "exponential", "tau": 0.05}
    for channel, sensor in zip(mapping["channels"], (7, 8, 5, 6)):
        channel["sensor"] = sensor
    moved = tmp_path / "bento_trigno.yaml"
    moved.write_text(yaml.safe_dump(mapping))
    features = EmgDifferential.from_mapping_file(str(moved), "elbow_flexion")
    assert (features.biceps, features.triceps) == ([7, 8], [5, 6])
    assert features.filter_spec["tau"] == 0.05
    with pytest.raises(ValueError, match="no single group drives 'wrist_flexion'"):
        EmgDifferential.from_mapping_file(path, "wrist_flexion")


def test_lfd_yaml_cannot_set_the_emg_filter_or_placement_again(tmp_path):
    user = tmp_path / "lfd.yaml"
    user.write_text("emg: {biceps_sensors: [1, 2], triceps_sensors: [3, 4], filter: {type: exponential}}\n")
    with pytest.raises(ConfigError) as caught:
        load_config("lfd.yaml", str(user))
    assert str(user) in str(caught.value) and "emg: unknown key" in str(caught.value)


def test_normalizer_maps_ranges_to_unit_interval_and_clamps():
    norm = Normalizer({"emg_differential": [-1e-3, 1e-3], "elbow_angle": [-0.4, 0.8]})
    np.testing.assert_allclose(norm("emg_differential", [-2e-3, 0.0, 5e-4, 1.0]), [0.0, 0.5, 0.75, 1.0])
    assert norm("elbow_angle", 0.8) == 1.0
    with pytest.raises(ConfigError, match="hi"):
        Normalizer({"x": [1.0, 1.0]})


def test_normalizer_from_config_takes_unset_ranges_from_the_arm_limits():
    config = load_config("lfd.yaml")
    limits = arm_joint_limits(config["arm_config"], ["elbow_flexion", *config["learned_joints"]])
    lo, hi = limits["elbow_flexion"]
    assert lo == pytest.approx((1784 - 2048) * 2 * math.pi / 4096) and hi == pytest.approx(
        (2570 - 2048) * 2 * math.pi / 4096
    )
    norm = Normalizer.from_config(config, limits)
    assert norm.lo_hi("hand") == limits["hand"]
    assert norm.lo_hi("elbow_angle") == limits["elbow_flexion"]


def test_reward_is_minus_absolute_angle_error():
    np.testing.assert_allclose(reward([0.5, -0.2], [0.1, 0.3]), [-0.4, -0.5])


def test_reactive_baseline_moves_at_the_bound_without_overshoot():
    assert reactive_command(1.0, 0.0, 0.04, 2.0) == 2.0
    assert reactive_command(0.01, 0.0, 0.04, 2.0) == pytest.approx(0.25)
    plant = JointPlant([-2.0], [2.0], 0.04, 2.0)
    plant.reset([0.0])
    targets = np.full((30, 1), 1.0)
    angles = reactive_trajectory(targets, plant)
    np.testing.assert_allclose(angles[:13, 0], np.minimum(0.08 * np.arange(13), 1.0))
    assert angles[-1, 0] == pytest.approx(1.0)
    assert np.all(angles <= 1.0 + 1e-12)


def test_plant_bounds_velocity_and_stops_at_limits():
    plant = JointPlant([-1.0, -1.0], [1.0, 1.0], 0.04, 2.0)
    plant.reset([0.0, 0.95])
    plant.advance([10.0, 2.0])
    assert plant.positions[0] == pytest.approx(0.08)
    assert plant.positions[1] == 1.0 and plant.velocities[1] == 0.0
    plant.advance([float("nan"), -1.0])  # a non-finite command holds
    assert plant.positions[0] == pytest.approx(0.08)
    assert plant.positions[1] == pytest.approx(0.96)


def test_plant_lag_matches_fine_integration():
    tau, period = 0.03, 0.04
    plant = JointPlant([-5.0], [5.0], period, 2.0, lag=tau)
    plant.reset([0.0])
    commands = [1.5, 1.5, -0.5, 2.0, 0.0]
    theta, v, dt = 0.0, 0.0, 1e-5
    for c in commands:
        plant.advance([c])
        for _ in range(round(period / dt)):
            v += (c - v) * dt / tau
            theta += v * dt
        assert plant.positions[0] == pytest.approx(theta, abs=1e-4)
        assert plant.velocities[0] == pytest.approx(v, abs=1e-3)


def test_actions_persist_for_whole_update_periods():
    assert hold_steps(0.04, 0.075) == 2
    assert hold_steps(0.04, 0.04) == 1
    assert hold_steps(0.04, 0.01) == 1
