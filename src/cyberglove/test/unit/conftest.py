"""Shared fixtures: a bridge server on a free loopback port, fed samples by the test, and the whole
cyberglove_server reading glove_sim on a pseudo-terminal."""

from __future__ import annotations

import os
import socket
import time

import pytest
import yaml

from bento_common.waiting import wait_for
from cyberglove.bridge import protocol
from cyberglove.bridge.server import BridgeServer, ServerSettings
from cyberglove.joints import GLOVE_18_JOINT_NAMES
from cyberglove.sample import GLOVE_OK, GloveSample


class FedServer:
    """A BridgeServer whose glove is the test: ``feed(n)`` publishes n samples 10 ms apart."""

    def __init__(self, **settings) -> None:
        settings.setdefault("host", "127.0.0.1")
        settings.setdefault("port", 0)
        self.server = BridgeServer(ServerSettings(**settings), self.describe)
        self.host, self.port = self.server.start()
        self.index = 0
        self.time = time.monotonic()
        self.server.set_condition(GLOVE_OK, "reading 18 sensors at 100 Hz")

    @staticmethod
    def describe() -> dict:
        return {"sensors": list(GLOVE_18_JOINT_NAMES), "glove_rate": 100.0, "calibration": "test@0"}

    def sample(self) -> GloveSample:
        raw = [(self.index % 100) / 100.0] * 18
        s = GloveSample(self.index, self.time, raw, [v * 2 for v in raw])
        self.index += 1
        self.time += 0.01
        return s

    def feed(self, count: int) -> None:
        for _ in range(count):
            self.server.publish(self.sample())

    def connect(self, rcvbuf: int = 0) -> socket.socket:
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if rcvbuf:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        sock.settimeout(10.0)
        sock.connect((self.host, self.port))
        wait_for(lambda: self.server.client_count >= 1, "the server to accept")
        return sock

    def reader(self, sock: socket.socket | None = None, rcvbuf: int = 0) -> Reader:
        """A Reader of ``sock``, or of a new connection to the server."""
        return Reader(sock if sock is not None else self.connect(rcvbuf))


class Reader:
    """Reads one connection: reply lines and records."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.buffer = b""
        self.decoder = protocol.RecordDecoder()
        self.records: list = []

    def line(self) -> bytes:
        while b"\n" not in self.buffer:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("closed")
            self.buffer += chunk
        end = self.buffer.index(b"\n") + 1
        line, self.buffer = self.buffer[:end], self.buffer[end:]
        return line

    def until(self, condition, what: str, timeout: float = 10.0):
        if self.buffer:
            self.records += self.decoder.feed(self.buffer)
            self.buffer = b""
        deadline = time.monotonic() + timeout
        while not condition(self.records):
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out waiting for {what}")
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError(f"closed while waiting for {what}")
            self.records += self.decoder.feed(chunk)
        return self.records

    def samples(self) -> list:
        return [r for r in self.records if isinstance(r, protocol.SampleRecord)]

    def closed(self, timeout: float = 10.0) -> bool:
        self.sock.settimeout(timeout)
        try:
            while True:
                chunk = self.sock.recv(65536)
                if not chunk:
                    return True
                self.records += self.decoder.feed(chunk)
        except ConnectionResetError:
            return True


@pytest.fixture()
def fed_server():
    servers = []

    def make(**settings) -> FedServer:
        server = FedServer(**settings)
        servers.append(server)
        return server

    yield make
    for s in servers:
        s.server.stop()


CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config")
SIM_CALIBRATION = os.path.join(CONFIG, "calibration", "glove_sim.cal")


@pytest.fixture()
def served_glove_with(tmp_path):
    """``make(hand, **settings)``: glove_sim holding ``hand`` on a pty, read by a GloveServer on a free
    loopback port; returns (glove, server, port). ``settings`` override cyberglove_server's defaults."""
    from cyberglove.bridge.glove_server import GloveServer
    from cyberglove.cli.cyberglove_server import DEFAULTS
    from cyberglove.emulator.glove_sim import GloveSim

    with open(os.path.join(CONFIG, "glove_sim.yaml")) as stream:
        ranges = yaml.safe_load(stream)["sensor_ranges"]
    running = []

    def make(hand, **settings):
        glove = GloveSim(18, hand, ranges, link=str(tmp_path / f"glove{len(running)}"))
        glove.start()
        port_file = str(tmp_path / f"port{len(running)}")
        options = dict(DEFAULTS, glove=glove.link, calibration=SIM_CALIBRATION, host="127.0.0.1", port=0,
                       port_file=port_file)
        server = GloveServer(dict(options, **settings))
        running.append((glove, server))
        server.start()  # writes the port file before it returns
        with open(port_file) as stream:
            return glove, server, int(stream.read())

    yield make
    for glove, server in running:
        server.stop()
        glove.close()
