"""A reader that stops reading, against the real server reading glove_sim on a pty, over loopback TCP."""

from __future__ import annotations

import socket
import time

from bento_common.waiting import wait_for
from cyberglove.emulator.hand import HeldHand
from cyberglove.joints import GLOVE_18_JOINT_NAMES

STALL_TIMEOUT = 2.0  # [s] the server's setting here
FILL_ALLOWANCE = 4.0  # [s] the reader's own small receive buffer and the server's bounded one filling


def test_a_reader_that_stops_reading_is_closed_within_the_stall_timeout(served_glove_with) -> None:
    _glove, server, port = served_glove_with(HeldHand(GLOVE_18_JOINT_NAMES, [0.0] * 18), rate=100.0,
                                             stall_timeout=STALL_TIMEOUT)
    wait_for(lambda: server.feed.counts["samples"] > 0, "the server reading the glove")
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # the reader's own buffer, kept small
    sock.settimeout(10)
    sock.connect(("127.0.0.1", port))
    sock.sendall(b"connect 0\n")
    line = b""
    while not line.endswith(b"\n"):
        line += sock.recv(1)
    assert line.startswith(b"OK ")
    stopped = time.monotonic()  # from here on the reader reads nothing
    wait_for(lambda: server.server.stats["closed_stalled"] == 1, "the stalled reader closed", timeout=120)
    took = time.monotonic() - stopped
    assert took < STALL_TIMEOUT + FILL_ALLOWANCE, f"closed {took:.1f} s after it stopped reading"
    sock.close()
