"""The bridge server as a child process on loopback, for tests and benchmarks that stop and restart it
(a killed or stopped server is what the client's reconnection has to survive)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys


class ServerProcess:
    """``cyberglove_server`` reading ``link`` on a free loopback port, written to ``port_file``."""

    def __init__(self, link: str, calibration: str, port_file: str) -> None:
        self.link, self.calibration, self.port_file = link, calibration, port_file
        self.process: subprocess.Popen | None = None

    def start(self) -> None:
        if os.path.exists(self.port_file):
            os.unlink(self.port_file)
        self.process = subprocess.Popen([
            sys.executable, "-m", "cyberglove.cli.cyberglove_server", "--glove", self.link,
            "--calibration", self.calibration, "--host", "127.0.0.1", "--port", "0",
            "--port-file", self.port_file, "--log-level", "warning"])

    def stop(self, how: int = signal.SIGTERM) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(how)
            self.process.wait(30)
        self.process = None
