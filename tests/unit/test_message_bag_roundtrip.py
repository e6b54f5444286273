"""Every message of the contract is written to a bag with rosbag and read back equal."""

from __future__ import annotations

import pytest

rosbag = pytest.importorskip("rosbag")

from bento_lfd_tests.contract import messages_equal, sample_messages  # noqa: E402


@pytest.mark.parametrize("compression", ["none", "bz2", "lz4"])
def test_contract_messages_round_trip_through_a_bag(tmp_path, compression: str) -> None:
    samples = sample_messages()
    path = str(tmp_path / "contract.bag")
    with rosbag.Bag(path, "w", compression=compression) as bag:
        for type_name, message in samples.items():
            bag.write("/" + type_name.replace("/", "_"), message, t=message.header.stamp)

    with rosbag.Bag(path) as bag:
        read = {msg._type: msg for _, msg, _ in bag.read_messages()}
        info = bag.get_type_and_topic_info()

    assert set(read) == set(samples)
    for type_name, message in samples.items():
        assert messages_equal(message, read[type_name]), type_name
        assert info.msg_types[type_name] == type(message)._md5sum


def test_messages_equal_detects_a_changed_field() -> None:
    message = sample_messages()["bento_controller/JointCommand"]
    changed = sample_messages()["bento_controller/JointCommand"]
    changed.velocity = [-1.5, 0.5]
    assert not messages_equal(message, changed)
