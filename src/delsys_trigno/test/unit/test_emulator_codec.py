"""The emulator's own codec: command packets as the server frames them, replies and samples as written."""

from __future__ import annotations

import numpy as np

from delsys_trigno.emulator.codec import CommandFramer, encode_reply, encode_samples, encode_stopped


def test_server_side_packets_may_hold_several_commands(feed_pieces) -> None:
    data = b"SENSOR 1 PAIRED?\r\nSENSOR 1 MODE?\r\n\r\nSTART\r\n\r\n"
    expected = ["SENSOR 1 PAIRED?", "SENSOR 1 MODE?", "START"]
    for cut in range(len(data) + 1):
        assert feed_pieces(CommandFramer(), data, [cut]) == expected
    assert feed_pieces(CommandFramer(), data, range(1, len(data))) == expected


def test_server_side_overlong_packet_becomes_an_unknown_command() -> None:
    framer = CommandFramer(max_packet_bytes=16)
    assert framer.feed(b"A" * 17) == [""]
    assert framer.feed(b"STOP\r\n\r\n") == ["STOP"]


def test_replies_samples_and_stopped_as_the_server_writes_them() -> None:
    assert encode_reply("OK") == b"OK\r\n\r\n"
    assert encode_stopped() == b"STOPPED\r\n"
    rows = np.array([[1.0, -2.0], [0.5, 3.0]])
    assert encode_samples(rows, little_endian=True) == np.array([1.0, -2.0, 0.5, 3.0], "<f4").tobytes()
    assert encode_samples(rows, little_endian=False) == np.array([1.0, -2.0, 0.5, 3.0], ">f4").tobytes()
