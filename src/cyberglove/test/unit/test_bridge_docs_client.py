"""A raw-socket client written from docs/cyberglove.md alone, against the real server reading glove_sim.

Only the documented facts are used: the `connect <seconds>` line, the `OK <json>` reply, the record
header (magic C7 47, version, type, uint16 length, CRC-32 of version..payload), the sample, status and
end layouts, little-endian throughout. Nothing of the package's bridge codec is imported.
"""

from __future__ import annotations

import json
import socket
import struct
import zlib

import pytest

from bento_common.waiting import wait_for
from cyberglove.emulator.hand import HeldHand
from cyberglove.joints import GLOVE_18_JOINT_NAMES

HELD = {"G_WristPitch": 0.3, "G_IndexMPJ": 1.0}


def read_records(sock: socket.socket, until_type: int, limit: int = 10000) -> list:
    """Records as (type, payload) until one of ``until_type``, following the documented framing."""
    buffer = b""
    records = []
    while len(records) < limit:
        start = buffer.find(b"\xc7\x47")
        if start < 0 or len(buffer) - start < 6:
            chunk = sock.recv(4096)
            assert chunk, "the server closed the connection"
            buffer += chunk
            continue
        buffer = buffer[start:]
        version, kind, length = struct.unpack_from("<BBH", buffer, 2)
        if version != 1 or length > 1024:
            buffer = buffer[1:]
            continue
        if len(buffer) < 6 + length + 4:
            buffer += sock.recv(4096)
            continue
        payload = buffer[6:6 + length]
        (crc,) = struct.unpack_from("<I", buffer, 6 + length)
        if crc != zlib.crc32(buffer[2:6 + length]):
            buffer = buffer[1:]
            continue
        buffer = buffer[6 + length + 4:]
        records.append((kind, payload))
        if kind == until_type:
            return records
    raise AssertionError("no record of the awaited type")


@pytest.fixture()
def served_glove(served_glove_with):
    # The held posture is there from the glove's first sample, so no sample can predate it.
    held = [HELD.get(name, 0.0) for name in GLOVE_18_JOINT_NAMES]
    glove, server, port = served_glove_with(HeldHand(GLOVE_18_JOINT_NAMES, held))
    wait_for(lambda: server.feed.counts["samples"] > 0, "the server reading the glove")
    return glove, port


def test_a_client_from_the_documentation_alone(served_glove) -> None:
    _glove, port = served_glove
    sock = socket.create_connection(("127.0.0.1", port), timeout=10)
    sock.sendall(b"connect 1\n")
    line = b""
    while not line.endswith(b"\n"):
        line += sock.recv(1)
    assert line.startswith(b"OK ")
    info = json.loads(line[3:])
    assert info["protocol"] == "cyberglove-bridge" and info["version"] == 1
    names = info["sensors"]
    assert names == list(GLOVE_18_JOINT_NAMES) and info["rate"] == 25.0
    records = read_records(sock, until_type=2)
    seqs = [struct.unpack_from("<I", payload)[0] for _, payload in records]
    assert seqs == list(range(len(records)))
    kind, payload = records[0]
    assert kind == 3 and payload[4] == 0 and payload[5:].decode("utf-8")
    samples = [payload for kind, payload in records if kind == 1]
    # The example's count: the first at once, then one per 1/rate s: rate·D + 1, or rate·D.
    assert info["duration"] == 1.0 and len(samples) in (25, 26), len(samples)
    for payload in samples:
        _seq, _index, _glove_time, _flags, n = struct.unpack_from("<IIdBB", payload)
        assert n == 18 and len(payload) == 18 + 8 * n
        values = struct.unpack_from(f"<{2 * n}f", payload, 18)
        raw, angles = values[:n], values[n:]
        assert all(0.0 <= v <= 1.0 for v in raw)
        for name, angle in HELD.items():
            assert angles[names.index(name)] == pytest.approx(angle, abs=0.012)  # one sensor count
    indices = [struct.unpack_from("<IIdBB", p)[1] for p in samples]
    # 100 Hz glove, 25 Hz records: every 4th glove sample, give or take the glove's jitter.
    assert (indices[-1] - indices[0]) / (len(indices) - 1) == pytest.approx(4.0, abs=0.5)
    end = records[-1][1]
    _, reason, sent = struct.unpack("<IBI", end)
    assert reason == 0 and sent == len(samples)
    sock.close()
