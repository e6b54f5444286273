"""The EMG mapping on a Myo armband: the Chapter 5 preset, pods instead of Trigno sensors, one sample
per message, and the elbow driven by pod 3 (biceps) against pod 8 (triceps)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from bento_common.validation import ConfigError
from bento_teleop.mapping.emg_config import load_mapping
from bento_teleop.mapping.emg_mapping import EmgMapping
from bento_teleop.mapping.emg_sources import MYO, EmgSource
from bento_teleop.mapping.trigno_loop import TrignoCommandLoop

PRESET = os.path.join(os.path.dirname(__file__), "..", "..", "config", "bento_myo.yaml")


def test_the_myo_preset_reads_pods_3_and_8_from_myo_emg():
    mapping = load_mapping(PRESET)
    assert mapping.source == EmgSource(MYO, "/myo_emg", 200.0)
    assert [(c.name, c.sensor) for c in mapping.channels] == [("biceps", 3), ("triceps", 8)]
    assert mapping.joint_names == ["elbow_flexion"]
    again = EmgMapping.from_config(mapping.to_config())
    assert again.to_config() == mapping.to_config() and again.source == mapping.source


def test_a_preset_without_a_source_is_the_trigno():
    config = load_mapping(PRESET).to_config()
    del config["source"]
    mapping = EmgMapping.from_config(config)
    assert mapping.source == EmgSource() and "source" not in mapping.to_config()


def test_a_myo_has_eight_pods():
    config = load_mapping(PRESET).to_config()
    config["channels"][1]["sensor"] = 9
    config["source"]["type"] = "bluetooth"
    with pytest.raises(ConfigError) as caught:
        EmgMapping.from_config(config, source="bento_myo.yaml")
    text = str(caught.value)
    assert "must be a Myo pod 1-8 (source myo), got 9" not in text  # not a Myo source any more
    assert "source.type: must be trigno or myo, got 'bluetooth'" in text
    config["source"]["type"] = "myo"
    with pytest.raises(ConfigError, match=r"channels\[1\] \(triceps\)\.sensor: must be a Myo pod 1-8"):
        EmgMapping.from_config(config)


def feed(loop, pods_of, seconds, start, seq):
    """200 Hz samples, each message one sample of 8 pods; returns the next seq and time."""
    rng = np.random.default_rng(seq)
    for k in range(int(seconds * 200)):
        t = start + k / 200.0
        assert loop.on_myo_sample(pods_of(rng), seq, t, t)
        seq += 1
    return seq, start + seconds


def pods(biceps: float, triceps: float):
    def sample(rng):
        values = np.clip(np.round(rng.standard_normal(8) * 3), -128, 127)
        values[2] = np.clip(round(rng.standard_normal() * biceps), -128, 127)
        values[7] = np.clip(round(rng.standard_normal() * triceps), -128, 127)
        return [int(v) for v in values]
    return sample


def test_biceps_flexes_and_triceps_extends_the_elbow():
    loop = TrignoCommandLoop(load_mapping(PRESET))
    seq, t = feed(loop, pods(2, 2), 1.0, 100.0, 1)
    assert loop.command(t).velocities[0] == 0.0  # at rest: below threshold
    seq, t = feed(loop, pods(60, 2), 1.0, t, seq)
    flex = loop.command(t).velocities[0]
    seq, t = feed(loop, pods(2, 60), 1.0, t, seq)
    extend = loop.command(t).velocities[0]
    assert flex > 0.5 and extend < -0.5 and abs(flex) <= 1.79 and abs(extend) <= 1.79
    assert loop.discontinuities == 0 and loop.status(t).hardware_id == "myo"


def test_a_lost_message_is_a_discontinuity_and_a_short_one_is_rejected():
    loop = TrignoCommandLoop(load_mapping(PRESET))
    assert loop.on_myo_sample([0] * 8, 5, 1.0, 1.0)
    assert loop.on_myo_sample([0] * 8, 7, 1.01, 1.01)
    assert loop.discontinuities == 1
    assert not loop.on_myo_sample([0] * 7, 8, 1.02, 1.02)
    assert loop.rejected == 1 and "8 pods" in loop.last_error
    assert loop.status(1.02).message.endswith("1 EMG batches rejected")
