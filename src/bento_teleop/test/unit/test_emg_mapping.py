"""The bento_trigno mapping maths: filters, threshold/max scaling, signed pair groups, configuration."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from bento_common.validation import ConfigError
from bento_teleop.mapping.emg_mapping import (
    DEFAULT_TAU,
    EmgMapping,
    ExponentialMav,
    JointScale,
    ProportionalGroup,
    WindowedMav,
    make_filter,
    rectify,
    scale_to_unit,
)

CONFIG = {
    "rate": 50.0,
    "stale_timeout": 0.1,
    "filter": {"type": "exponential", "tau": DEFAULT_TAU},
    "channels": [
        {"name": "biceps_1", "sensor": 1, "gain": 1000.0, "threshold": 0.1, "max": 1.1},
        {"name": "biceps_2", "sensor": 2, "gain": 1000.0, "threshold": 0.1, "max": 1.1},
        {"name": "triceps_1", "sensor": 3, "gain": 1000.0, "threshold": 0.1, "max": 1.1},
        {"name": "triceps_2", "sensor": 4, "gain": 1000.0, "threshold": 0.1, "max": 1.1},
    ],
    "groups": [
        {
            "name": "elbow",
            "positive": ["biceps_1", "biceps_2"],
            "negative": ["triceps_1", "triceps_2"],
            "joints": [{"name": "elbow_flexion", "scale": 1.5, "bound": 2.0}],
        }
    ],
}


def reference_exponential(x: np.ndarray, tau: float) -> np.ndarray:
    """The thesis's recursion, sample by sample, as the oracle for the vectorized filter."""
    s = np.zeros(x.shape[1])
    out = np.empty_like(x, dtype=np.float64)
    for n in range(x.shape[0]):
        s = (1.0 - tau) * s + tau * np.abs(x[n])
        out[n] = s
    return out


def test_rectify_is_absolute_value():
    np.testing.assert_array_equal(rectify(np.array([[-1.0, 2.0], [3.0, -0.5]])), [[1.0, 2.0], [3.0, 0.5]])


def test_exponential_matches_the_recursion():
    x = np.random.default_rng(1).normal(0, 1e-3, size=(500, 3))
    f = ExponentialMav(3)
    assert f.tau == DEFAULT_TAU
    np.testing.assert_allclose(f.filter(x), reference_exponential(x, DEFAULT_TAU), rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(f.value, reference_exponential(x, DEFAULT_TAU)[-1], rtol=1e-12)


@pytest.mark.parametrize("make", [lambda: ExponentialMav(4, 0.037), lambda: WindowedMav(4, 37)])
def test_filter_state_carries_across_batches(make):
    x = np.random.default_rng(2).normal(0, 1e-3, size=(1000, 4))
    whole = make().filter(x)
    split = make()
    pieces, start = [], 0
    for size in [1, 27, 0, 5, 36, 27, 300, 2, 602]:
        pieces.append(split.filter(x[start : start + size]))
        start += size
    assert start == len(x)
    np.testing.assert_allclose(np.concatenate(pieces), whole, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(split.value, whole[-1], rtol=1e-9)


def test_exponential_converges_to_mean_absolute_value():
    f = ExponentialMav(1)
    out = f.filter(np.tile([[0.002], [-0.002]], (500, 1)))
    assert out[-1, 0] == pytest.approx(0.002, rel=1e-6)


def test_windowed_mav_is_the_window_mean():
    x = np.random.default_rng(3).normal(size=(100, 2))
    out = WindowedMav(2, 10).filter(x)
    np.testing.assert_allclose(out[50], np.abs(x[41:51]).mean(axis=0))
    np.testing.assert_allclose(out[3], np.abs(x[0:4]).sum(axis=0) / 10)


def test_filters_reject_bad_batches():
    f = ExponentialMav(2)
    with pytest.raises(ValueError, match="shape"):
        f.filter(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="NaN"):
        f.filter(np.array([[0.0, np.nan]]))
    np.testing.assert_array_equal(f.value, [0.0, 0.0])


def test_reset_returns_to_rest():
    for f in (ExponentialMav(2), WindowedMav(2, 5)):
        f.filter(np.ones((20, 2)))
        f.reset()
        np.testing.assert_array_equal(f.value, [0.0, 0.0])
        assert f.filter(np.zeros((1, 2)))[0, 0] == 0.0


def test_make_filter_and_its_errors():
    assert isinstance(make_filter({"type": "window", "window": 200}, 2), WindowedMav)
    assert make_filter({}, 2).tau == DEFAULT_TAU
    with pytest.raises(ConfigError, match=r"type: 'median' is not one of"):
        make_filter({"type": "median"}, 2)
    with pytest.raises(ConfigError, match=r"tau: must be in \(0, 1\], got 1.5"):
        make_filter({"type": "exponential", "tau": 1.5}, 2)
    with pytest.raises(ConfigError, match="window: missing"):
        make_filter({"type": "window"}, 2)
    with pytest.raises(ConfigError, match="size: unknown key"):
        make_filter({"type": "window", "window": 3, "size": 4}, 2)


def test_scale_threshold_gives_zero_max_gives_one_and_caps():
    t, m = 0.2, 1.2
    np.testing.assert_allclose(
        scale_to_unit(np.array([0.0, 0.2, 0.7, 1.2, 5.0]), t, m), [0.0, 0.0, 0.5, 1.0, 1.0]
    )


def test_scale_refuses_an_empty_range():
    with pytest.raises(ValueError, match="maximum > threshold"):
        scale_to_unit(np.array([1.0]), 0.5, 0.5)


def test_scale_broadcasts_per_channel():
    out = scale_to_unit(np.array([[1.0, 1.0], [3.0, 3.0]]), np.array([0.0, 1.0]), np.array([2.0, 5.0]))
    np.testing.assert_allclose(out, [[0.5, 0.0], [1.0, 0.5]])


def test_group_gives_signed_output_within_bound():
    group = ProportionalGroup(
        "elbow", [0], [1], [JointScale("elbow_flexion", 3.0, 2.0), JointScale("w", -1.0, 2.0)]
    )
    assert group.drive(np.array([0.5, 0.0])) == pytest.approx(0.5)
    assert group.drive(np.array([0.0, 0.5])) == pytest.approx(-0.5)
    np.testing.assert_allclose(group.velocities(np.array([0.5, 0.0])), [1.5, -0.5])
    np.testing.assert_allclose(group.velocities(np.array([0.0, 1.0])), [-2.0, 1.0])  # capped at the bound
    np.testing.assert_allclose(group.velocities(np.array([0.7, 0.7])), [0.0, 0.0])  # co-contraction


def test_group_combine_modes():
    mean = ProportionalGroup("g", [0, 1], [2], [JointScale("j", 1.0, 2.0)])
    most = ProportionalGroup("g", [0, 1], [2], [JointScale("j", 1.0, 2.0)], combine="max")
    outputs = np.array([1.0, 0.0, 0.25])
    assert mean.drive(outputs) == pytest.approx(0.25)
    assert most.drive(outputs) == pytest.approx(0.75)
    with pytest.raises(ConfigError, match="combine"):
        ProportionalGroup("g", [0], [1], [JointScale("j", 1.0, 2.0)], combine="sum")


def drive(mapping: EmgMapping, amplitudes_v, samples=2000) -> np.ndarray:
    """Square-wave EMG of the given amplitude per channel [V]: its MAV is the amplitude."""
    signs = np.where(np.arange(samples) % 2 == 0, 1.0, -1.0)[:, None]
    mapping.update(signs * np.asarray(amplitudes_v)[None, :])
    return mapping.joint_velocities()[1]


def test_mapping_biceps_positive_triceps_negative():
    mapping = EmgMapping.from_config(CONFIG)
    assert mapping.joint_names == ["elbow_flexion"]
    # 0.6 mV x 1000 = 0.6, halfway between threshold 0.1 and max 1.1 -> output 0.5 -> 1.5 x 0.5
    assert drive(mapping, [0.0006, 0.0006, 0.0, 0.0])[0] == pytest.approx(0.75, rel=1e-6)
    assert drive(mapping, [0.0, 0.0, 0.0006, 0.0006])[0] == pytest.approx(-0.75, rel=1e-6)
    assert drive(mapping, [0.00005, 0.00005, 0.0, 0.0])[0] == 0.0  # below threshold
    assert drive(mapping, [0.01, 0.01, 0.0, 0.0])[0] == pytest.approx(1.5)  # capped at max, scale 1.5
    np.testing.assert_allclose(mapping.outputs(), [1.0, 1.0, 0.0, 0.0], atol=1e-9)


def test_mapping_picks_columns_by_sensor_id():
    mapping = EmgMapping.from_config(CONFIG)
    batch = np.zeros((400, 16))
    batch[:, 2] = 0.0006  # sensor 3: triceps_1
    batch[:, 3] = 0.0006  # sensor 4: triceps_2
    batch[:, 0] = 0.5  # sensor 1 is in the batch at column 15 instead
    ids = [16, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 1]
    mapping.update(batch, sensor_ids=ids)
    np.testing.assert_allclose(mapping.smoothed, [0.0, 0.0, 0.0006, 0.0006], rtol=1e-6)
    with pytest.raises(ValueError, match="sensors"):
        mapping.update(np.zeros((1, 2)), sensor_ids=[1, 2])


def test_set_channel_retunes_live_and_rejects_invalid():
    mapping = EmgMapping.from_config(CONFIG)
    before = drive(mapping, [0.0006, 0.0006, 0.0, 0.0])[0]
    mapping.set_channel(0, threshold=0.6)
    mapping.set_channel(1, threshold=0.6)
    assert before > 0.0
    assert mapping.joint_velocities()[1][0] == 0.0
    with pytest.raises(ConfigError, match="greater than threshold"):
        mapping.set_channel(0, maximum=0.5)
    assert mapping.channels[0].maximum == 1.1  # the invalid change was not applied


def test_config_round_trip():
    mapping = EmgMapping.from_config(CONFIG)
    mapping.set_channel(2, gain=2000.0)
    again = EmgMapping.from_config(mapping.to_config())
    assert again.to_config() == mapping.to_config()
    assert again.channels[2].gain == 2000.0


def broken(path, value):
    config = copy.deepcopy(CONFIG)
    target = config
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return config


@pytest.mark.parametrize(
    "path, value, problem",
    [
        (["channels"], KeyError, "channels: missing"),
        (["channels"], [], "channels: at least one EMG channel is needed"),
        (["channels", 0, "gain"], KeyError, "channels[0] (biceps_1).gain: missing"),
        (["channels", 0, "gain"], -1.0, "channels[0] (biceps_1).gain: must be above 0, got -1.0"),
        (["channels", 0, "gain"], "high", "channels[0] (biceps_1).gain: must be a number, got 'high'"),
        (["channels", 0, "max"], 0.05, "channels[0] (biceps_1).max: 0.05 must be greater than threshold 0.1"),
        (["channels", 0, "threshold"], float("nan"),
         "channels[0] (biceps_1).threshold: must be a finite number, got nan"),
        (["channels", 0, "sensor"], 17,
         "channels[0] (biceps_1).sensor: must be a Trigno sensor number 1-16, got 17"),
        (["channels", 0, "sensor"], 1.5,
         "channels[0] (biceps_1).sensor: must be a Trigno sensor number 1-16, got 1.5"),
        (["channels", 1, "name"], "biceps_1",
         "channels[1] (biceps_1).name: duplicate channel name 'biceps_1' (also channels[0])"),
        (["channels", 0, "offset"], 0.0, "channels[0] (biceps_1).offset: unknown key"),
        (["groups", 0, "positive"], ["biceps_3"], "groups[0] (elbow).positive: names unknown channels "
         "['biceps_3'] (known: ['biceps_1', 'biceps_2', 'triceps_1', 'triceps_2'])"),
        (["groups", 0, "joints", 0, "bound"], 0.0,
         "groups[0] (elbow).joints[0] (elbow_flexion).bound: must be > 0 rad/s, got 0.0"),
        (["groups", 0, "joints"], [], "groups[0] (elbow).joints: needs at least one joint"),
        (["rate"], 0.0, "rate: must be > 0 Hz, got 0.0"),
        (["stale_timeout"], -1.0, "stale_timeout: must be > 0 s, got -1.0"),
        (["filter"], {"type": "kalman"}, "filter.type: 'kalman' is not one of 'exponential', 'window'"),
    ],
)
def test_config_validation_errors_are_clear(path, value, problem):
    with pytest.raises(ConfigError) as info:
        EmgMapping.from_config(broken(path, value))
    assert info.value.problems[0] == problem, info.value.problems


def test_every_mapping_problem_is_listed_in_file_order():
    config = broken(["channels", 0, "gain"], -1.0)
    config["channels"][2]["sensor"] = 17
    config["groups"][0]["joints"][0]["bound"] = 0.0
    with pytest.raises(ConfigError) as info:
        EmgMapping.from_config(config, source="preset.yaml")
    assert info.value.problems == [
        "channels[0] (biceps_1).gain: must be above 0, got -1.0",
        "channels[2] (triceps_1).sensor: must be a Trigno sensor number 1-16, got 17",
        "groups[0] (elbow).joints[0] (elbow_flexion).bound: must be > 0 rad/s, got 0.0",
    ]
    assert str(info.value).startswith("invalid bento_trigno configuration preset.yaml:")


def test_joint_in_two_groups_is_rejected():
    config = copy.deepcopy(CONFIG)
    config["groups"].append(copy.deepcopy(config["groups"][0]))
    with pytest.raises(ConfigError, match="more than one group"):
        EmgMapping.from_config(config)
