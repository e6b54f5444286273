"""The bridge protocol codec: records survive every split, corruption is skipped, commands are parsed."""

from __future__ import annotations

import json
import random
import struct

import pytest

from cyberglove.bridge import protocol
from cyberglove.bridge.protocol import (
    CommandError,
    EndRecord,
    RecordDecoder,
    ReplyError,
    SampleRecord,
    StatusRecord,
)

RAW = [i / 20 for i in range(18)]
ANGLES = [i / 10 - 0.9 for i in range(18)]


def stream_of(count: int) -> tuple:
    records = [protocol.encode_status(0, 0, "reading 18 sensors at 100 Hz")]
    records += [protocol.encode_sample(i, 4 * i, 10.0 + 0.04 * i, RAW, ANGLES, i % 2)
                for i in range(1, count)]
    records.append(protocol.encode_end(count, protocol.END_DURATION, count - 1))
    return records, b"".join(records)


def test_a_sample_round_trips() -> None:
    (record,) = RecordDecoder().feed(protocol.encode_sample(7, 28, 1234.5678, RAW, ANGLES, 1))
    assert isinstance(record, SampleRecord)
    assert (record.seq, record.index, record.glove_time, record.flags) == (7, 28, 1234.5678, 1)
    assert record.raw == pytest.approx(RAW) and record.angles == pytest.approx(ANGLES)


def test_sample_layout_is_as_documented() -> None:
    data = protocol.encode_sample(1, 2, 3.0, RAW, ANGLES)
    assert data[:2] == b"\xc7\x47" and data[2] == 1 and data[3] == 1
    assert struct.unpack_from("<H", data, 4)[0] == 18 + 8 * 18 == len(data) - 10


def test_end_and_status_round_trip() -> None:
    records = RecordDecoder().feed(protocol.encode_end(9, protocol.END_STOPPED, 8)
                                   + protocol.encode_status(10, 2, "glove unplugged ünïcode"))
    assert records == [EndRecord(9, protocol.END_STOPPED, 8), StatusRecord(10, 2, "glove unplugged ünïcode")]


@pytest.mark.parametrize("chunk", [1, 2, 3, 7, 50, 161, 1000])
def test_every_split_gives_the_same_records(chunk: int) -> None:
    _records, data = stream_of(20)
    decoder = RecordDecoder()
    out = []
    for i in range(0, len(data), chunk):
        out += decoder.feed(data[i:i + chunk])
    assert [r.seq for r in out] == list(range(21))
    assert decoder.skipped_bytes == 0 and decoder.bad_records == 0


def test_a_corrupted_byte_loses_only_its_record() -> None:
    records, _ = stream_of(10)
    rng = random.Random(3)
    for victim in range(1, 10):
        corrupted = bytearray(records[victim])
        position = rng.randrange(len(corrupted))
        corrupted[position] ^= 1 << rng.randrange(8)
        data = b"".join(records[:victim]) + bytes(corrupted) + b"".join(records[victim + 1:])
        decoder = RecordDecoder()
        out = decoder.feed(data)
        assert [r.seq for r in out] == [s for s in range(11) if s != victim], (victim, position)
        assert decoder.bad_records >= 1 or decoder.skipped_bytes > 0


def test_garbage_and_false_magics_between_records_are_skipped() -> None:
    records, _ = stream_of(5)
    garbage = b"ERR nonsense\n\xc7G\x01\x01\xff\x00\xc7" + bytes(range(256))
    data = records[0] + garbage + b"".join(records[1:])
    decoder = RecordDecoder()
    out = []
    for i in range(0, len(data), 5):
        out += decoder.feed(data[i:i + 5])
    assert [r.seq for r in out] == list(range(6))
    assert decoder.skipped_bytes >= len(garbage) - 10


def test_a_truncated_record_is_held_until_complete() -> None:
    data = protocol.encode_sample(1, 1, 1.0, RAW, ANGLES)
    decoder = RecordDecoder()
    assert decoder.feed(data[:-1]) == []
    assert len(decoder.feed(data[-1:])) == 1


def test_a_payload_that_does_not_fit_its_type_is_refused() -> None:
    body = struct.pack("<IIdBB", 1, 1, 1.0, 0, 18) + b"\0" * 10  # says 18 joints, carries fewer values
    head = protocol.HEADER.pack(protocol.MAGIC, 1, protocol.SAMPLE, len(body))
    import zlib
    frame = head + body + struct.pack("<I", zlib.crc32(head[2:] + body))
    decoder = RecordDecoder()
    assert decoder.feed(frame) == [] and decoder.bad_records >= 1


@pytest.mark.parametrize("line, parsed", [
    (b"connect 10", ("connect", 10.0)),
    (b"CONNECT 0.5\r", ("connect", 0.5)),
    (b"connect 0", ("connect", 0.0)),
    (b"  stop  ", ("stop", None)),
])
def test_commands(line: bytes, parsed: tuple) -> None:
    assert protocol.parse_command(line) == parsed


@pytest.mark.parametrize("line, problem", [
    (b"", "empty"),
    (b"connect", "usage"),
    (b"connect ten", "not a number"),
    (b"connect -1", "0 or more"),
    (b"connect nan", "0 or more"),
    (b"connect inf", "0 or more"),
    (b"hello", "unknown command"),
    (b"\xff\xfe", "ASCII"),
])
def test_bad_commands(line: bytes, problem: str) -> None:
    with pytest.raises(CommandError, match=problem):
        protocol.parse_command(line)


def test_replies() -> None:
    info = {"protocol": "cyberglove-bridge", "version": 1, "sensors": ["G_A"]}
    assert protocol.parse_reply(protocol.ok_line(info)) == info
    with pytest.raises(ReplyError, match="refused: no glove"):
        protocol.parse_reply(protocol.err_line("no glove yet"))
    with pytest.raises(ReplyError, match="version 2"):
        protocol.parse_reply(b"OK " + json.dumps(dict(info, version=2)).encode() + b"\n")
    with pytest.raises(ReplyError, match="does not speak"):
        protocol.parse_reply(b'OK {"protocol": "other"}\n')
    with pytest.raises(ReplyError, match="not a reply"):
        protocol.parse_reply(b"HTTP/1.1 400 Bad Request\r\n")
