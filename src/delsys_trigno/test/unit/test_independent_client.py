"""The emulator serves what the public clients expect.

The client here is written from the published facts of the Trigno SDK alone and shares no code with
the package: the emulator is started as a separate process through its command line.
"""

from __future__ import annotations

import os
import socket
import struct
import subprocess
import sys
import time

import pytest

PACKAGE_SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "src")


def recv_until(sock: socket.socket, end: bytes, timeout: float = 10.0) -> bytes:
    data = b""
    deadline = time.monotonic() + timeout
    while not data.endswith(end):
        assert time.monotonic() < deadline, f"no {end!r} after {data!r}"
        chunk = sock.recv(1)
        assert chunk, "connection closed"
        data += chunk
    return data


def recv_exactly(sock: socket.socket, n: int) -> bytes:
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        assert chunk, "connection closed"
        data += chunk
    return data


@pytest.fixture()
def emulator():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.abspath(PACKAGE_SRC) + os.pathsep + env.get("PYTHONPATH", "")
    args = [sys.executable, "-m", "delsys_trigno.cli.trigno_emulator", "--command-port", "0"]
    args += ["--emg-port", "0", "--acc-port", "0", "--im-emg-port", "0", "--im-aux-port", "0"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline()
        assert line.startswith("trigno_sim listening on"), line
        ports = {}
        for item in line.split("listening on", 1)[1].split(","):
            name, port = item.split()
            ports[name] = int(port)
        yield ports
    finally:
        proc.terminate()
        proc.wait(10)


def test_banner_start_and_1728_byte_emg_blocks(emulator) -> None:
    command = socket.create_connection(("127.0.0.1", emulator["command"]), timeout=10)
    banner = recv_until(command, b"\r\n\r\n")
    assert banner.startswith(b"Delsys Trigno System Digital Protocol Version")
    emg = socket.create_connection(("127.0.0.1", emulator["emg"]), timeout=10)
    acc = socket.create_connection(("127.0.0.1", emulator["acc"]), timeout=10)
    command.sendall(b"START\r\n\r\n")
    assert recv_until(command, b"\r\n\r\n") == b"OK\r\n\r\n"
    started = time.monotonic()
    values = []
    for _ in range(20):  # 20 frames of 27 samples x 16 channels x 4 bytes
        block = recv_exactly(emg, 1728)
        values.extend(struct.unpack("<432f", block))
    elapsed = time.monotonic() - started
    assert all(abs(v) <= 0.011 for v in values)
    assert any(v != 0.0 for v in values)
    assert elapsed > 0.15, "frames are paced in real time (20 x 13.5 ms)"
    for _ in range(5):  # 2 samples x 48 floats per frame
        xyz = struct.unpack("<96f", recv_exactly(acc, 384))
        for k in range(0, 96, 3):
            norm = (xyz[k] ** 2 + xyz[k + 1] ** 2 + xyz[k + 2] ** 2) ** 0.5
            assert 0.9 < norm < 1.1, "a resting sensor measures 1 g"
    command.sendall(b"STOP\r\n\r\n")
    assert recv_until(command, b"\r\n\r\n") == b"OK\r\n\r\n"
    command.sendall(b"WHAT IS THIS\r\n\r\n")
    assert recv_until(command, b"\r\n\r\n") == b"INVALID COMMAND\r\n\r\n"
    command.sendall(b"SENSOR 1 PAIRED?\r\nSENSOR 1 TYPE?\r\n\r\n")
    assert recv_until(command, b"\r\n\r\n") == b"YES\r\n\r\n"
    assert recv_until(command, b"\r\n\r\n") == b"D\r\n\r\n"
    command.sendall(b"QUIT\r\n\r\n")
    assert recv_until(command, b"\r\n\r\n") == b"OK\r\n\r\n"
    for sock in (command, emg, acc):
        sock.close()
