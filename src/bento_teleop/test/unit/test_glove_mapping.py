"""bento_cyberglove's core: the glove mapping (weights, scale, offset, limits, rate) and its command loop."""

from __future__ import annotations

import math
import os

import pytest
import yaml

from bento_common.validation import ConfigError
from bento_controller.config import load_arm_config
from bento_teleop.mapping.glove_loop import RECONFIGURE_SLOTS, GloveCommandLoop
from bento_teleop.mapping.glove_mapping import GloveMapping, joint_limits, load_glove_mapping

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config")
ARM = load_arm_config(os.path.join(CONFIG, "..", "..", "bento_controller", "config", "bento_arm.yaml"))
PRESET = os.path.join(CONFIG, "bento_cyberglove.yaml")
FINGERS = ["G_IndexMPJ", "G_IndexPIJ", "G_MiddleMPJ", "G_MiddlePIJ", "G_RingMPJ", "G_RingPIJ",
           "G_PinkieMPJ", "G_PinkiePIJ"]
NAMES = ["G_WristPitch", *FINGERS]


def preset() -> dict:
    with open(PRESET) as stream:
        return yaml.safe_load(stream)


def sample(wrist: float, fingers) -> list:
    values = fingers if isinstance(fingers, list) else [fingers] * len(FINGERS)
    return [wrist, *values]


def test_the_preset_is_the_thesis_mapping() -> None:
    mapping = load_glove_mapping(PRESET, ARM)
    assert mapping.joint_names == ["wrist_flexion", "hand"]
    with open(os.path.join(CONFIG, "..", "..", "acrl_lfd", "config", "lfd.yaml")) as stream:
        demo = yaml.safe_load(stream)["demonstration"]
    # The same targets acrl_lfd's demonstration mapping gives, for an open hand, a fist and between.
    span = demo["finger_flexion_closed"] - demo["finger_flexion_open"]
    for flexion in (demo["finger_flexion_open"], 0.7, demo["finger_flexion_closed"]):
        mapping.reset()
        wrist, hand = mapping.targets(NAMES, sample(0.3, flexion), 0.0)
        closure = (flexion - demo["finger_flexion_open"]) / span
        assert hand == pytest.approx(demo["hand_open"] + (demo["hand_closed"] - demo["hand_open"]) * closure,
                                     abs=1e-6)
        assert wrist == pytest.approx(demo["wrist_pitch_sign"] * 0.3)
    assert sorted(demo["finger_joints"]) == sorted(FINGERS)


def test_a_weighted_set_is_a_weighted_mean() -> None:
    data = preset()
    data["channels"][1]["glove"] = {"G_IndexMPJ": 3, "G_MiddleMPJ": 1}
    data["channels"][1].update(scale=1.0, offset=0.0)
    mapping = GloveMapping.from_config(data, ARM)
    names = ["G_WristPitch", "G_IndexMPJ", "G_MiddleMPJ"]
    assert mapping.targets(names, [0.0, 0.8, 0.4], 0.0)[1] == pytest.approx(0.7)


def test_targets_are_clamped_to_the_preset_and_the_arm() -> None:
    data = preset()
    data["channels"][0].update(min=-5.0, max=5.0)
    mapping = GloveMapping.from_config(data, ARM)
    low, high = joint_limits(ARM, "wrist_flexion")
    assert mapping.channels[0].min == pytest.approx(low) and mapping.channels[0].max == pytest.approx(high)
    assert mapping.targets(NAMES, sample(9.0, 9.0), 0.0) == pytest.approx([high, 1.0])
    mapping.reset()
    assert mapping.targets(NAMES, sample(-9.0, -9.0), 0.0) == pytest.approx([low, 0.0])


def test_the_target_moves_at_most_max_rate() -> None:
    mapping = load_glove_mapping(PRESET, ARM)
    assert mapping.targets(NAMES, sample(0.0, 0.15), 0.0)[0] == 0.0
    assert mapping.targets(NAMES, sample(1.0, 0.15), 0.04)[0] == pytest.approx(0.08)  # 2 rad/s x 40 ms
    assert mapping.targets(NAMES, sample(1.0, 0.15), 0.5)[0] == pytest.approx(1.0)


def test_bad_samples_change_nothing() -> None:
    mapping = load_glove_mapping(PRESET, ARM)
    mapping.targets(NAMES, sample(0.2, 0.15), 0.0)
    before = list(mapping.last)
    with pytest.raises(ValueError, match="lacks G_IndexMPJ"):
        mapping.targets(["G_WristPitch"], [0.1], 0.04)
    with pytest.raises(ValueError, match="non-finite"):
        mapping.targets(NAMES, sample(math.nan, 0.15), 0.04)
    with pytest.raises(ValueError, match="names"):
        mapping.targets(NAMES, [0.1], 0.04)
    assert mapping.last == before


def test_bad_presets_report_every_problem() -> None:
    data = preset()
    data["channels"][0].update(max=-2.0, max_rate=0.0, glove="WristPitch")
    data["channels"][1]["joint"] = "wrist_flexion"
    data["rate"] = -1
    with pytest.raises(ConfigError) as info:
        GloveMapping.from_config(data, ARM, source="preset.yaml")
    text = str(info.value)
    for problem in ("rate: must be > 0 Hz", "channels[0].glove: must be a G_* glove joint",
                    "channels[0].max: -2.0 must be greater than min", "channels[0].max_rate: must be > 0",
                    "driven by more than one channel"):
        assert problem in text, problem
    data = preset()
    data["channels"][0]["joint"] = "thumb"
    with pytest.raises(ConfigError, match="not a joint of the arm"):
        GloveMapping.from_config(data, ARM)
    data = preset()
    data["channels"][1]["glove"] = {"G_IndexMPJ": 0}
    with pytest.raises(ConfigError, match="must not all be 0"):
        GloveMapping.from_config(data, ARM)


def test_the_loop_commands_fresh_samples_at_the_rate_and_stops_when_stale() -> None:
    loop = GloveCommandLoop(load_glove_mapping(PRESET, ARM))
    assert loop.on_sample(NAMES, sample(0.1, 0.15), stamp=10.0, now=10.01) is not None
    assert loop.on_sample(NAMES, sample(0.1, 0.15), stamp=10.01, now=10.02) is None  # sooner than 25 Hz
    command = loop.on_sample(NAMES, sample(0.1, 0.15), stamp=10.04, now=10.05)
    assert command is not None and command.names == ["wrist_flexion", "hand"] and command.stamp == 10.04
    assert loop.on_sample(NAMES, sample(0.1, 0.15), stamp=10.08, now=11.0) is None  # stale on arrival
    assert loop.stale_samples == 1
    assert loop.check(10.2) is False and loop.live
    assert loop.check(10.5) is True and not loop.live  # no fresh sample for 0.25 s
    assert loop.stalls == 1 and "stale" in loop.status(10.5).message
    assert loop.on_sample(NAMES, sample(0.1, 0.15), stamp=12.0, now=12.01) is not None
    assert loop.status(12.02).level == 0


def test_reconfigure_applies_valid_gains_and_keeps_the_rest() -> None:
    mapping = load_glove_mapping(PRESET, ARM)
    defaults = {f"ch{i}_{k}": 0.0 for i in range(5) for k in ("scale", "offset", "max_rate")}
    slots = RECONFIGURE_SLOTS.count(defaults)
    assert slots == 5
    values = RECONFIGURE_SLOTS.values(mapping, slots)
    assert values["ch1_scale"] == pytest.approx(0.9090909)
    config = dict(values, ch0_scale=0.5, ch1_max_rate=-1.0)
    config, errors = RECONFIGURE_SLOTS.apply(mapping, config, slots)
    assert mapping.channels[0].scale == 0.5
    assert len(errors) == 1 and "slot 1 (hand)" in errors[0]
    assert config["ch1_max_rate"] == mapping.channels[1].max_rate == 2.0


@pytest.mark.parametrize("rate, expected", [(100.0, 100), (25.0, 25)])
def test_a_jittery_100_hz_glove_is_thinned_evenly_to_the_rate(rate: float, expected: int) -> None:
    data = preset()
    data["rate"] = rate
    loop = GloveCommandLoop(GloveMapping.from_config(data, ARM))
    jitter = [0.002, -0.002, 0.0, 0.001, -0.001]
    sent = 0
    for i in range(100):  # one second of glove samples 10 ms apart, +-2 ms of jitter
        stamp = 100.0 + 0.01 * i + jitter[i % len(jitter)]
        sent += loop.on_sample(NAMES, sample(0.1, 0.15), stamp=stamp, now=stamp + 0.001) is not None
    assert sent == expected
