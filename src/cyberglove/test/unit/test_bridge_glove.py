"""The bridge in front of glove_sim on a pseudo-terminal, over loopback TCP: what a client is told."""

from __future__ import annotations

import os
import socket

from bento_common.waiting import wait_for
from cyberglove.emulator.hand import HeldHand
from cyberglove.joints import GLOVE_18_JOINT_NAMES

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config")
SIM_CALIBRATION = os.path.join(CONFIG, "calibration", "glove_sim.cal")


def reply_to_connect(port: int) -> bytes:
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(b"connect 1\n")
        line = b""
        while not line.endswith(b"\n"):
            chunk = sock.recv(1)
            assert chunk, "closed before a reply"
            line += chunk
        return line


def test_a_calibration_missing_a_joint_is_named_not_taken_for_no_glove(served_glove_with, tmp_path) -> None:
    with open(SIM_CALIBRATION) as stream:
        text = stream.read()
    start = text.index('<Joint name="G_ThumbMPJ">')
    end = text.index("</Joint>", start) + len("</Joint>")
    partial = tmp_path / "partial.cal"
    partial.write_text(text[:start] + text[end:])
    _glove, server, port = served_glove_with(HeldHand(GLOVE_18_JOINT_NAMES, [0.0] * 18),
                                             calibration=str(partial))
    wait_for(lambda: "G_ThumbMPJ" in server.server.condition[1], "the glove opened, the file refused")
    line = reply_to_connect(port)
    assert line.startswith(b"ERR the calibration does not fit the glove: "), line
    assert b"no calibration for G_ThumbMPJ" in line, line
