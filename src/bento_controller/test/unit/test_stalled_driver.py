"""A driver process frozen by SIGSTOP during a VELOCITY stream: the servo stops on its own within the horizon.

The driver (a ServoBusDriver with a command stream, in its own process) talks to the servo-bus emulator
on a pty; the emulator runs in the test process and keeps moving its servos while the driver is stopped,
as real servos do. After SIGCONT the driver logs the stall and counts it.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import pytest
import yaml

from bento_common.waiting import wait_for
from bento_controller.config import load_arm_config
from bento_controller.control_table import RAD_PER_TICK
from bento_controller.emulator.dynamixel_sim import DynamixelSim

CONFIG_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "config")
SPEED = 0.1  # [rad/s], the stream of the stall a lab reported
SHOULDER = 1  # servo id; its Goal Position limit in both presets is 3073
LIMIT = 3073

# The driver process: streams VELOCITY SPEED on the shoulder every 20 ms until "stop" on stdin;
# "stats" prints the bus's stall count as JSON; "quit" stops the bus and exits.
DRIVER = """
import json, logging, sys, threading, time
from bento_controller.config import load_arm_config
from bento_controller.driver.bus import ServoBusDriver
from bento_controller.driver.commands import VELOCITY
logging.basicConfig(level=logging.INFO, stream=sys.stderr, format="%(levelname)s %(message)s")
bus = ServoBusDriver(load_arm_config(sys.argv[1]).with_port(sys.argv[2]))
bus.connect(timeout=5.0)
bus.start()
streaming = threading.Event()
streaming.set()
def stream():
    while True:
        if streaming.is_set():
            bus.submit(["shoulder_rotation"], [VELOCITY], [], [float(sys.argv[3])])
        time.sleep(0.02)
threading.Thread(target=stream, daemon=True).start()
print("ready", flush=True)
for line in sys.stdin:
    word = line.strip()
    if word == "stop":
        streaming.clear()
        print("stopped", flush=True)
    elif word == "stats":
        snap = bus.snapshot()
        print(json.dumps({"stalls": snap.stalls, "longest_stall": snap.longest_stall}), flush=True)
    elif word == "quit":
        break
bus.stop(shutdown="hold")
"""


def _collect(stream, sink: list) -> None:
    sink.extend(iter(stream.readline, ""))


class _Driver:
    """The driver process, its stdout lines and its stderr (the log) collected by threads."""

    def __init__(self, config: str, link: str):
        self.proc = subprocess.Popen(
            [sys.executable, "-c", DRIVER, config, link, str(SPEED)], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)
        self.out: list[str] = []
        self.log: list[str] = []
        for stream, sink in ((self.proc.stdout, self.out), (self.proc.stderr, self.log)):
            threading.Thread(target=_collect, args=(stream, sink), daemon=True).start()

    def send(self, word: str) -> None:
        self.proc.stdin.write(word + "\n")
        self.proc.stdin.flush()

    def reply(self, prefix: str) -> str:
        wait_for(lambda: any(line.startswith(prefix) for line in self.out), f"the driver's {prefix!r} line",
                 timeout=10.0)
        return next(line for line in self.out if line.startswith(prefix))

    def stats(self) -> dict | None:
        """The bus's stall figures once it has counted one (a loaded machine may add short ones)."""
        asked = len([line for line in self.out if line.startswith("{")])
        self.send("stats")
        wait_for(lambda: len([line for line in self.out if line.startswith("{")]) > asked, "the stats reply",
                 timeout=10.0)
        stats = json.loads([line for line in self.out if line.startswith("{")][-1])
        return stats if stats["stalls"] >= 1 else None

    def close(self) -> None:
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGCONT)
            self.send("quit")
            try:
                self.proc.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def _position(sim: DynamixelSim) -> float:
    with sim.lock:
        return sim.bus.servo(SHOULDER).position


def _still_for(sim: DynamixelSim, span: float, timeout: float) -> tuple[float, float]:
    """Sample the shoulder every 5 ms until it has not moved for ``span`` s: (when it stopped, where)."""
    samples: list[tuple[float, float]] = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        now, where = time.monotonic(), _position(sim)
        samples.append((now, where))
        first_same = next(k for k in range(len(samples) - 1, -1, -1)
                          if k == 0 or samples[k - 1][1] != where)
        if now - samples[first_same][0] >= span:  # stopped at or before samples[first_same]
            return samples[first_same][0], where
        time.sleep(0.005)
    raise AssertionError(f"the shoulder was still moving {timeout:g} s after the driver froze: "
                         f"{samples[0][1]:.1f} -> {samples[-1][1]:.1f} ticks")


@pytest.mark.parametrize("preset", ["bento_arm.yaml", "mx2_arm.yaml"])
def test_a_frozen_driver_leaves_the_joint_stopped_within_the_horizon(tmp_path, preset: str) -> None:
    config = os.path.join(CONFIG_DIR, preset)
    with open(config) as stream:
        data = yaml.safe_load(stream)
    horizon = load_arm_config(data).bus.velocity_horizon
    link = str(tmp_path / "ttyBENTO")
    sim = DynamixelSim.from_arm_config(data, link=link)
    sim.start()
    driver = _Driver(config, link)
    try:
        driver.reply("ready")
        start = _position(sim)
        assert start < LIMIT - 600
        # Positive evidence of the stream: the shoulder runs up at the commanded speed.
        wait_for(lambda: _position(sim) > start + 15, "the shoulder moving up under the stream", timeout=10.0)
        os.kill(driver.proc.pid, signal.SIGSTOP)
        frozen, frozen_at = time.monotonic(), _position(sim)
        # Still for three horizons: longer than any goal a running driver could have left ahead.
        stopped, stopped_at = _still_for(sim, span=3 * horizon, timeout=3.0)
        settle = 2 * RAD_PER_TICK / SPEED + 0.25  # the lead's rounding ticks at SPEED; sampling jitter
        assert stopped - frozen <= horizon + settle
        assert stopped_at - frozen_at <= math.ceil(SPEED * horizon / RAD_PER_TICK) + 3
        # And it stays there, far from the limit, while the driver is still frozen (2 s of samples).
        _still_for(sim, span=2.0, timeout=3.0)
        assert _position(sim) == stopped_at < LIMIT - 500
        stalled_for = time.monotonic() - frozen
        os.kill(driver.proc.pid, signal.SIGCONT)
        driver.send("stop")
        driver.reply("stopped")
        # The bus thread logs and counts the stall at its first cycle after the resume: ask until it has.
        stats = wait_for(driver.stats, "the driver counting the stall", timeout=10.0)
        assert stalled_for - 0.5 < stats["longest_stall"] < stalled_for + 1.0
        assert wait_for(lambda: any("control loop was stalled for" in line for line in driver.log),
                        "the stall in the driver's log", timeout=10.0)
    finally:
        driver.close()
        sim.stop()
