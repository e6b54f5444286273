"""Bags: written with the record phase's topics, readable by rosbag and rosbags, robust to bad data."""

from __future__ import annotations

import hashlib
import os

import numpy as np
import pytest

from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.bags import BagError, read_streams
from acrl_lfd.demonstrations.dataset import load_dataset
from acrl_lfd.subject.recording import write_session
from acrl_lfd.subject.virtual_subject import VirtualSubject

# Bag reading and writing go through rosbag and the generated message classes.
pytestmark = pytest.mark.ros

TYPES = {
    "/trigno/emg": "delsys_trigno/EmgBatch",
    "/trigno/imu": "delsys_trigno/AuxBatch",
    "/cyberglove/calibrated/joint_states": "sensor_msgs/JointState",
    "/bento/joint_states": "sensor_msgs/JointState",
    "/lfd/targets": "sensor_msgs/JointState",
}


@pytest.fixture(scope="module")
def lfd():
    return load_config("lfd.yaml")


@pytest.fixture(scope="module")
def session(lfd):
    return VirtualSubject(
        load_config("subject.yaml", None, {"session": {"duration": 12.0, "seed": 3}}), lfd
    ).synthesize()


@pytest.fixture(scope="module")
def bag_path(tmp_path_factory, session, lfd):
    path = str(tmp_path_factory.mktemp("bags") / "session.bag")
    write_session(session, path, lfd["topics"])
    return path


def _digest(path):
    with open(path, "rb") as stream:
        return hashlib.sha256(stream.read()).hexdigest()


def test_bag_has_the_record_phase_topics_and_types_for_rosbag(bag_path, session):
    import rosbag

    with rosbag.Bag(bag_path) as bag:
        info = bag.get_type_and_topic_info().topics
        assert {topic: info[topic].msg_type for topic in info} == TYPES
        assert info["/trigno/emg"].message_count == session.emg.shape[0] // 27
        _, msg, _ = next(bag.read_messages(topics=["/trigno/emg"]))
        assert (
            msg.rate == 2000.0 and msg.samples == 27 and list(bytearray(msg.sensor_ids)) == list(range(1, 17))
        )
        np.testing.assert_array_equal(
            np.asarray(msg.data, dtype=np.float32).reshape(27, 16), session.emg[:27]
        )


def test_bag_is_readable_by_the_independent_rosbags_package(bag_path, session):
    from pathlib import Path

    from rosbags.highlevel import AnyReader

    with AnyReader([Path(bag_path)]) as reader:
        # rosbags names types the ROS 2 way: package/msg/Name
        assert {c.topic: c.msgtype.replace("/msg/", "/") for c in reader.connections} == TYPES
        emg = [c for c in reader.connections if c.topic == "/trigno/emg"]
        frames = []
        for connection, _, raw in reader.messages(connections=emg):
            msg = reader.deserialize(raw, connection.msgtype)
            frames.append(np.asarray(msg.data).reshape(msg.samples, len(msg.sensor_ids)))
        np.testing.assert_array_equal(np.concatenate(frames), session.emg)
        targets = [c for c in reader.connections if c.topic == "/lfd/targets"]
        first = next(iter(reader.messages(connections=targets)))
        msg = reader.deserialize(first[2], first[0].msgtype)
        assert list(msg.name) == ["wrist_rotation", "wrist_flexion", "hand"]


def test_dataset_aligns_streams_onto_the_update_grid(bag_path, session, lfd):
    data = load_dataset([bag_path], lfd)
    assert np.allclose(np.diff(data.time), 0.04)
    assert data.duration == pytest.approx(session.duration, abs=0.2)
    assert np.isfinite(data.targets).all() and np.isfinite(data.emg_differential).all()
    # Zero-order hold: each row holds the latest sample at or before its time. The streams all start
    # at the session's first sample, so row k is at k * 0.04 s after it (to the bag clock's rounding).
    grid = data.time
    latest = np.searchsorted(session.target_times, grid + 1e-6, side="right") - 1
    np.testing.assert_allclose(data.targets, session.targets[latest], atol=1e-9)
    latest = np.searchsorted(session.joint_state_times, grid + 1e-6, side="right") - 1
    np.testing.assert_allclose(data.elbow_angle, session.joint_positions[latest, 1], atol=1e-9)


def test_truncated_bag_is_recovered_from_a_copy_and_the_original_is_untouched(bag_path, tmp_path, lfd):
    cut = str(tmp_path / "cut.bag")
    with open(bag_path, "rb") as stream:
        content = stream.read()
    with open(cut, "wb") as stream:
        stream.write(content[: int(len(content) * 0.7)])
    before = _digest(cut)
    data = load_dataset([cut], lfd)
    assert _digest(cut) == before
    assert any("unindexed" in note for note in data.notes)
    assert 2.0 < data.duration < 12.0


def test_unreadable_bag_gives_a_clear_error(tmp_path, lfd):
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"this is not a bag\n" * 100)
    with pytest.raises(BagError, match=r"junk\.bag"):
        load_dataset([str(junk)], lfd)
    with pytest.raises(BagError, match="does not exist"):
        load_dataset([str(tmp_path / "missing.bag")], lfd)


def test_nans_in_streams_are_skipped_and_reported(session, lfd, tmp_path):
    import copy

    bad = copy.deepcopy(session)
    bad.emg[1000:1010, 0] = np.nan
    bad.targets[50:53, 1] = np.nan
    bad.joint_positions[20, 1] = np.inf
    path = str(tmp_path / "nan.bag")
    write_session(bad, path, lfd["topics"])
    streams = read_streams(
        path,
        lfd["topics"],
        [1, 2, 3, 4],
        5,
        ["elbow_flexion"],
        ["wrist_rotation", "wrist_flexion", "hand"],
        [],
    )
    assert streams.report.skipped == {"/trigno/emg": 10, "/lfd/targets": 3, "/bento/joint_states": 1}
    data = load_dataset([path], lfd)
    assert np.isfinite(data.emg_differential).all() and np.isfinite(data.targets).all()
    assert any("NaN" in note for note in data.notes)


def test_bag_without_targets_uses_the_glove_and_wrist_imu(session, lfd, tmp_path):
    topics = dict(lfd["topics"], targets="/not_recorded")
    path = str(tmp_path / "no_targets.bag")
    write_session(session, path, topics)
    with_targets = str(tmp_path / "with_targets.bag")
    write_session(session, with_targets, lfd["topics"])
    data = load_dataset([path], lfd)
    reference = load_dataset([with_targets], lfd)
    assert any("computed from the glove" in note for note in data.notes)
    np.testing.assert_allclose(data.targets, reference.targets, atol=1e-5)


def test_bag_lacking_a_required_stream_is_reported(session, lfd, tmp_path):
    topics = dict(lfd["topics"], emg="/elsewhere")
    path = str(tmp_path / "no_emg.bag")
    write_session(session, path, topics)
    with pytest.raises(BagError, match="lacks /trigno/emg"):
        load_dataset([path], lfd)
    assert os.path.getsize(path) > 0
