"""The reader's codec: records, error replies, queries and the sample-period command."""

from __future__ import annotations

import pytest

from cyberglove.glove import protocol
from cyberglove.glove.protocol import (
    GloveUnpluggedError,
    ProtocolError,
    Record,
    SampleError,
    error_for,
    parse_record,
)


def test_a_record_gives_its_bytes_and_status() -> None:
    data = bytes(range(1, 19))
    record = parse_record(b"G" + data + b"\x06\x00", b"G", 18, True)
    assert record.values == tuple(range(1, 19))
    assert record.status == 6
    assert record.normalized()[0] == 0.0


def test_normalisation_is_that_of_sr_cyberglove() -> None:
    assert Record((1, 128, 254)).normalized() == (0.0, 127 / 254, 253 / 254)


@pytest.mark.parametrize("frame, problem", [
    (b"S" + bytes([5] * 18) + b"\x00", "starts with"),
    (b"G" + bytes([5] * 17) + b"\x00\x00", "sensor 17 reads 0"),
    (b"G" + bytes([5] * 18) + b"\x01", "ends with NUL"),
    (b"G" + bytes([5] * 18), "is 20 bytes"),
])
def test_malformed_records_are_protocol_errors(frame: bytes, problem: str) -> None:
    with pytest.raises(ProtocolError, match=problem):
        parse_record(frame, b"G", 18, False)


def test_error_replies_are_their_own_exceptions() -> None:
    assert isinstance(error_for(ord("s")), SampleError)
    assert isinstance(error_for(ord("g")), GloveUnpluggedError)
    assert isinstance(error_for(ord("x")), ProtocolError)


@pytest.mark.parametrize("rate, command, period", [
    (100.0, b"t 1152 1\r", 0.01),
    (45.0, b"t 2560 1\r", 2560 / 115200),
    (10.0, b"t 11520 1\r", 0.1),
    (1.0, b"t 57600 2\r", 1.0),
])
def test_period_commands_match_the_known_glove_settings(rate: float, command: bytes, period: float) -> None:
    assert protocol.period_command(rate) == command
    assert protocol.period_of(command) == pytest.approx(period)


def test_period_outside_the_glove_range_is_refused() -> None:
    with pytest.raises(ValueError, match=r"0\.1-1000 Hz"):
        protocol.period_command(0.0)


def test_queries() -> None:
    assert protocol.parse_sensor_count(b"?S\x12\x00") == 18
    assert protocol.parse_sensor_count(b"?S\x16\x00") == 22
    with pytest.raises(ProtocolError, match="18 or 22"):
        protocol.parse_sensor_count(b"?S\x05\x00")
    with pytest.raises(ProtocolError):
        protocol.parse_sensor_count(b"?W\x12\x00")
    assert protocol.parse_wrist(b"?W\x01") is True
    with pytest.raises(ProtocolError):
        protocol.parse_wrist(b"?W\x07")
