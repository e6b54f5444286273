"""bento_trigno presets: the shipped YAML is valid and thesis-shaped; save/load round-trips tuned values."""

from __future__ import annotations

import os

import pytest

from bento_common.validation import ConfigError
from bento_teleop.mapping.emg_config import load_mapping, read_mapping_config, save_mapping
from bento_teleop.mapping.emg_mapping import DEFAULT_TAU

PRESET = os.path.join(os.path.dirname(__file__), "..", "..", "config", "bento_trigno.yaml")


def test_shipped_preset_is_the_thesis_mapping():
    mapping = load_mapping(PRESET)
    assert mapping.filter.tau == DEFAULT_TAU
    assert mapping.joint_names == ["elbow_flexion"]
    (elbow,) = mapping.groups
    names = mapping.channel_names
    assert [names[i] for i in elbow.positive] == ["biceps_1", "biceps_2"]
    assert [names[i] for i in elbow.negative] == ["triceps_1", "triceps_2"]
    assert all(j.bound <= 2.0 for j in elbow.joints)  # the stack's velocity bound


def test_save_then_load_keeps_tuned_values(tmp_path):
    mapping = load_mapping(PRESET)
    mapping.set_channel(0, gain=1234.5, threshold=0.07, maximum=0.9)
    target = tmp_path / "tuned.yaml"
    save_mapping(str(target), mapping)
    again = load_mapping(str(target))
    assert again.to_config() == mapping.to_config()
    assert again.channels[0].gain == 1234.5
    assert [p.name for p in tmp_path.iterdir()] == ["tuned.yaml"]  # no temporary left behind


def test_save_failure_keeps_the_old_file(tmp_path):
    target = tmp_path / "tuned.yaml"
    target.write_text("kept: true\n")
    with pytest.raises(Exception, match="represent"):
        mapping = load_mapping(PRESET)
        mapping.rate = object()  # not representable as YAML: the dump fails before anything is written
        save_mapping(str(target), mapping)
    assert target.read_text() == "kept: true\n"


def test_save_into_a_missing_directory_fails_and_makes_nothing(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such directory"):
        save_mapping(str(tmp_path / "missing" / "tuned.yaml"), load_mapping(PRESET))
    assert list(tmp_path.iterdir()) == []


def test_load_errors_name_the_file(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        read_mapping_config(str(tmp_path / "absent.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("channels: [\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_mapping(str(bad))
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="must be a mapping"):
        load_mapping(str(bad))
    bad.write_text("channels: []\ngroups: []\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml:\n  channels: at least one"):
        load_mapping(str(bad))
