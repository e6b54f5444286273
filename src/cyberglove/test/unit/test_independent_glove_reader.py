"""glove_sim checked by a minimal glove reader written here from the published protocol facts only.

Facts used (CyberGlove serial protocol as CyberGlove drivers for ROS use it): 'G' returns 'G', one byte
per sensor in 1..254 and a NUL; with the status byte on ("u 1\\r") it sits before the NUL; an error
reply puts 'e' and 's' (sample error) or 'g' (unplugged) in place of the NUL; '?S' returns
'?', 'S', the sensor count and NUL; '?W' returns '?', 'W' and the wrist toggle; "t 1152 1\\r" sets
100 Hz; 'S' streams records that start with 'S' until ^C (0x03). Nothing of the package's reader is
used: plain os.read/os.write on the pty with termios in raw mode.
"""

from __future__ import annotations

import os
import select
import termios
import time
import tty

import pytest

from cyberglove.emulator.glove_sim import GloveSim
from cyberglove.emulator.hand import HeldHand
from cyberglove.joints import joint_names


class MiniReader:
    def __init__(self, path: str) -> None:
        self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(self.fd)
        termios.tcflush(self.fd, termios.TCIOFLUSH)

    def close(self) -> None:
        os.close(self.fd)

    def send(self, data: bytes) -> None:
        os.write(self.fd, data)

    def read(self, count: int, timeout: float = 2.0) -> bytes:
        out = b""
        deadline = time.monotonic() + timeout
        while len(out) < count:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            ready, _, _ = select.select([self.fd], [], [], remaining)
            if ready:
                out += os.read(self.fd, count - len(out))
        return out

    def read_until(self, end: bytes, limit: int = 64) -> bytes:
        out = b""
        while not out.endswith(end) and len(out) < limit:
            byte = self.read(1)
            if not byte:
                break
            out += byte
        return out


@pytest.fixture()
def glove():
    sim = GloveSim(18, HeldHand(joint_names(18)), {n: (0.0, 1.0) for n in joint_names(18)}).start()
    reader = MiniReader(sim.port)
    yield sim, reader
    reader.close()
    sim.close()


def test_queries_and_one_record(glove) -> None:
    sim, r = glove
    r.send(b"?S")
    assert r.read(4) == b"?S\x12\x00"
    r.send(b"?W")
    assert r.read(3) == b"?W\x01"
    sim.hand.set({"G_ThumbRotate": 0.5, "G_WristYaw": 1.0})
    r.send(b"G")
    reply = r.read(20)
    assert len(reply) == 20 and reply[0:1] == b"G" and reply[-1] == 0
    data = reply[1:19]
    assert all(1 <= b <= 254 for b in data)
    assert (data[0] - 1) / 254 == pytest.approx(0.5, abs=1 / 254)  # (v - 1) / 254 normalisation
    assert data[-1] == 254


def test_status_byte_and_sample_period(glove) -> None:
    _sim, r = glove
    r.send(b"u 1\r")
    assert r.read_until(b"\r") == b"u 1\r"  # the emulator echoes ASCII commands
    r.send(b"t 1152 1\r")
    assert r.read_until(b"\r") == b"t 1152 1\r"
    r.send(b"G")
    reply = r.read(21)
    assert len(reply) == 21 and reply[-1] == 0
    assert reply[19] & 0x04  # the wrist light is on


def test_error_replies_replace_the_nul(glove) -> None:
    sim, r = glove
    sim.inject("sample_error", 1)
    r.send(b"G")
    reply = r.read(21)
    assert reply[0:1] == b"G" and reply[-2:] == b"es"
    r.send(b"G")
    assert r.read(20)[-1] == 0
    sim.inject("unplugged")
    r.send(b"G")
    assert r.read(21)[-2:] == b"eg"


def test_streaming_at_100_hz_and_stop(glove) -> None:
    sim, r = glove
    r.send(b"t 1152 1\r")
    r.read_until(b"\r")
    r.send(b"S")
    start = time.monotonic()
    records = [r.read(20) for _ in range(50)]
    elapsed = time.monotonic() - start
    assert all(rec[0:1] == b"S" and rec[-1] == 0 and 0 not in rec[1:19] for rec in records)
    assert elapsed > 0.3  # paced by the glove, not a burst (50 records at 100 Hz take ~0.5 s)
    r.send(b"\x03")
    # After ^C the stream ends: a query is answered and then nothing but its reply arrives.
    deadline = time.monotonic() + 5
    while sim.streaming and time.monotonic() < deadline:
        r.read(20, timeout=0.05)
    assert not sim.streaming
    termios.tcflush(r.fd, termios.TCIFLUSH)
    r.send(b"?S")
    assert r.read(4)[-4:] == b"?S\x12\x00"
