"""The record phase's live demonstration mapping, without ROS: the offline mapping's targets, a safe wrist."""

from __future__ import annotations

import math

import numpy as np
import pytest

from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.mapping import DemonstrationMapping, roll_quaternion
from acrl_lfd.runtime.live_mapping import LiveDemonstrationMapping
from bento_common.validation import ConfigError
from cyberglove.joints import GLOVE_18_JOINT_NAMES

SETTINGS = {"stale_timeout": 0.25, "wrist_joint": "wrist_rotation", "max_rate": 2.0}
QUAT = ["quat_w", "quat_x", "quat_y", "quat_z"]


@pytest.fixture()
def mapping():
    return DemonstrationMapping(load_config("lfd.yaml")["demonstration"])


def imu_batch(core, rolls, stamp, sensor=5):
    quats = roll_quaternion(np.asarray(rolls), np.zeros(len(rolls)), np.zeros(len(rolls)))
    ids = bytes([1, 1, 1, 1, sensor, sensor, sensor, sensor])
    data = np.concatenate([np.tile([1.0, 0, 0, 0], (len(rolls), 1)), quats], axis=1).ravel()
    core.on_imu(ids, QUAT + QUAT, len(rolls), data.tolist(), stamp, 148.148, received=stamp)


def glove(pitch=0.2, fingers=0.7):
    values = np.zeros(len(GLOVE_18_JOINT_NAMES))
    for k, name in enumerate(GLOVE_18_JOINT_NAMES):
        if name == "G_WristPitch":
            values[k] = pitch
        elif name.endswith(("MPJ", "PIJ")) and not name.startswith("G_Thumb"):
            values[k] = fingers
    return values


def test_targets_are_the_offline_mappings(mapping):
    core = LiveDemonstrationMapping(mapping, SETTINGS, (-2.5, 2.5))
    imu_batch(core, [3.0, 3.1], stamp=10.0)
    sample = glove()
    out = core.on_glove(GLOVE_18_JOINT_NAMES, sample, 10.02, received=10.02)
    expected = mapping.targets(sample[None, :], np.array([3.1]), GLOVE_18_JOINT_NAMES)[0]
    np.testing.assert_allclose(out.values, expected, atol=1e-9)
    assert out.names == ("wrist_rotation", "wrist_flexion", "hand")
    assert out.wrist_command == pytest.approx(expected[0])


def test_a_stale_or_missing_orientation_gives_no_target(mapping):
    core = LiveDemonstrationMapping(mapping, SETTINGS, (-2.5, 2.5))
    assert core.on_glove(GLOVE_18_JOINT_NAMES, glove(), 1.0, 1.0) is None  # none seen yet
    imu_batch(core, [3.0], stamp=1.0, sensor=4)  # not the training wrist
    assert core.skipped_imu == 1 and core.roll is None
    imu_batch(core, [3.0], stamp=1.0)
    assert core.on_glove(GLOVE_18_JOINT_NAMES, glove(), 1.2, 1.2) is not None
    assert core.on_glove(GLOVE_18_JOINT_NAMES, glove(), 1.3, 1.3) is None  # 0.3 s old
    assert core.stale == 2


def test_freshness_is_when_the_orientation_arrived(mapping):
    """A busy machine delivers a batch late: its samples are old by their stamps, but it just arrived."""
    core = LiveDemonstrationMapping(mapping, SETTINGS, (-2.5, 2.5))
    core.on_imu(bytes([5] * 4), QUAT, 1, [1.0, 0.0, 0.0, 0.0], 5.0, 148.148, received=5.8)
    assert core.on_glove(GLOVE_18_JOINT_NAMES, glove(), 5.8, received=5.85) is not None
    assert core.on_glove(GLOVE_18_JOINT_NAMES, glove(), 5.9, received=6.1) is None


def test_bad_samples_are_refused(mapping):
    core = LiveDemonstrationMapping(mapping, SETTINGS, (-2.5, 2.5))
    imu_batch(core, [math.nan], stamp=1.0)
    assert core.roll is None and core.skipped_imu == 1
    imu_batch(core, [3.0], stamp=1.0)
    bad = glove()
    bad[list(GLOVE_18_JOINT_NAMES).index("G_IndexMPJ")] = math.nan
    with pytest.raises(ValueError, match="NaN"):
        core.on_glove(GLOVE_18_JOINT_NAMES, bad, 1.01, 1.01)
    with pytest.raises(ValueError, match="names but"):
        core.on_glove(GLOVE_18_JOINT_NAMES, glove()[:5], 1.01, 1.01)


def test_the_wrist_command_is_clamped_and_rate_limited(mapping):
    core = LiveDemonstrationMapping(mapping, SETTINGS, (-0.5, 0.5))
    imu_batch(core, [mapping.roll_for(np.array([0.0]))[0]], stamp=0.0)
    assert core.on_glove(GLOVE_18_JOINT_NAMES, glove(), 0.0, 0.0).wrist_command == pytest.approx(0.0)
    imu_batch(core, [mapping.roll_for(np.array([1.2]))[0]], stamp=0.1)
    out = core.on_glove(GLOVE_18_JOINT_NAMES, glove(), 0.1, 0.1)
    assert out.wrist_command == pytest.approx(0.2)  # 2 rad/s
    for k in range(2, 10):
        imu_batch(core, [mapping.roll_for(np.array([1.2]))[0]], stamp=0.1 * k)
        out = core.on_glove(GLOVE_18_JOINT_NAMES, glove(), 0.1 * k, 0.1 * k)
    assert out.wrist_command == pytest.approx(0.5)  # the joint's limit
    assert out.values[0] == pytest.approx(1.2)  # the target itself is what was demonstrated


def test_wrong_parameters_are_named(mapping):
    with pytest.raises(ConfigError, match="max_rate"):
        LiveDemonstrationMapping(mapping, dict(SETTINGS, max_rate=0), (-1.0, 1.0))
