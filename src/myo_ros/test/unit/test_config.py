"""myo_raw's and myo_sim's parameters: the presets are valid, wrong values are named all at once."""

from __future__ import annotations

import os

import pytest

from bento_common.validation import ConfigError, read_yaml_mapping
from myo_ros.config import raw_node_settings, sim_settings

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config")


def test_the_presets_are_valid_and_give_the_thesis_topics():
    config, options = raw_node_settings(read_yaml_mapping(os.path.join(CONFIG, "myo_raw.yaml")))
    assert config.emg_mode == "raw" and config.port == "" and config.timeouts.command == 1.0
    assert (options.emg_topic, options.imu_topic, options.arm_topic, options.gest_topic) == (
        "myo_emg", "myo_imu", "myo_arm", "myo_gest")
    sim = sim_settings(read_yaml_mapping(os.path.join(CONFIG, "myo_sim.yaml")))
    assert sim["firmware"] == [1, 5, 1970, 2]


def test_every_wrong_parameter_is_reported_together():
    with pytest.raises(ConfigError) as caught:
        raw_node_settings({"emg_mode": "hidden", "mac": "12:34", "command_timeout": 0,
                           "backoff_initial": 9.0, "backoff_max": 1.0, "emg_topik": "x"}, "/myo_raw")
    text = str(caught.value)
    for fragment in ("emg_mode", "'hidden' is not an EMG mode", "mac", "FA:3A:9A:16:C4:12", "command_timeout",
                     "backoff_initial 9.0 is above backoff_max 1.0", "emg_topik", "/myo_raw"):
        assert fragment in text, fragment


def test_non_finite_timeouts_are_refused():
    with pytest.raises(ConfigError, match="stall_timeout"):
        raw_node_settings({"stall_timeout": float("nan")})


def test_sim_parameters_are_checked():
    with pytest.raises(ConfigError) as caught:
        sim_settings({"signal": "noise", "classifier_bytes": 4, "firmware": [1, 2], "address": "x"})
    text = str(caught.value)
    for fragment in ("'noise' is not a signal", "3 or 6 bytes, not 4", "firmware", "address"):
        assert fragment in text, fragment
