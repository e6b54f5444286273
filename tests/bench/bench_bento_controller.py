#!/usr/bin/env python3
"""Benchmark: the Bento Arm driver's bus loop and node, against the servo-bus emulator at 1 Mbps.

The emulator holds every reply for its wire time (bytes at the baud rate plus Return Delay Time),
so cycle rates are bounded by the wire limit printed beside them. USB adapter latency is not in
the emulator: on the arm the U2D2 adds about 1 ms per read with the udev rule's 1 ms latency timer.

1. Full cycle rate (one state read + one sync write) for 5 servos, P1 and P2, Return Delay Time 0
   and 500 us, with the loop unthrottled.  Goal: >= 200 cycles/s on P1.
2. Command-to-bus latency at the configured 200 Hz loop: from ``submit()`` to the end of the sync
   write carrying the command.
3. /bento/joint_states jitter at 50 Hz (receive intervals, and header stamp intervals) on a
   private roscore.  Goal: under 2 ms.
4. CPU use of the driver node at a 100 Hz loop.  Goal: under 10 % of one core.

    tools/env.sh python tests/bench/bench_bento_controller.py [--seconds 5]
"""

from __future__ import annotations

import argparse
import os
import random
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import yaml

WORKSPACE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG_DIR = os.path.join(WORKSPACE, "src", "bento_controller", "config")
sys.path.insert(0, os.path.join(WORKSPACE, "src", "bento_controller", "src"))

from private_roslaunch import process_cpu_seconds  # noqa: E402

from bento_common.testing.roscore import PrivateRoscore  # noqa: E402
from bento_controller.config import load_arm_config  # noqa: E402
from bento_controller.driver.bus import ServoBusDriver  # noqa: E402
from bento_controller.driver.commands import POSITION, VELOCITY  # noqa: E402
from bento_controller.driver.servo_link import wire_limit  # noqa: E402
from bento_controller.emulator.dynamixel_sim import DynamixelSim  # noqa: E402


def arm_data(name: str, **bus) -> dict:
    with open(os.path.join(CONFIG_DIR, name)) as stream:
        data = yaml.safe_load(stream)
    data["bus"].update(bus)
    return data


def summary(name: str, values_s) -> str:
    ms = np.asarray(values_s) * 1000.0
    if ms.size == 0:
        return f"{name:<46} no samples"
    p50, p99 = np.percentile(ms, [50, 99])
    return (f"{name:<46} n={ms.size:<6d} mean {ms.mean():6.3f}  p50 {p50:6.3f}  p99 {p99:6.3f}  "
            f"max {ms.max():6.3f} ms")


def cycle_rate(tmp: str, config: str, delay_us: int, seconds: float) -> None:
    data = arm_data(config, loop_rate=100000, publish_rate=50, return_delay_us=delay_us)
    link = os.path.join(tmp, f"ttyRATE_{config}_{delay_us}")
    with DynamixelSim.from_arm_config(data, link=link, return_delay_us=delay_us):
        arm = load_arm_config(data).with_port(link)
        bus = ServoBusDriver(arm)
        bus.connect(timeout=5.0)
        bus.start()
        try:
            time.sleep(0.5)
            start_cycles, start = bus.cycles, time.monotonic()
            time.sleep(seconds)
            rate = (bus.cycles - start_cycles) / (time.monotonic() - start)
            errors = sum(s.comm_errors for s in bus.snapshot().servos)
        finally:
            bus.stop(shutdown="hold")
    print(f"  P{arm.bus.protocol:.1f} return delay {delay_us:3d} us: {rate:7.1f} cycles/s "
          f"(wire limit {wire_limit(arm, delay_us):6.1f}), comm errors {errors}")


def command_latency(tmp: str, config: str, seconds: float) -> None:
    data = arm_data(config)
    link = os.path.join(tmp, f"ttyLAT_{config}")
    with DynamixelSim.from_arm_config(data, link=link, return_delay_us=0):
        arm = load_arm_config(data).with_port(link)
        bus = ServoBusDriver(arm)
        bus.connect(timeout=5.0)
        bus.start()
        try:
            time.sleep(0.3)
            bus.latencies.clear()
            rng = random.Random(1)
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline:
                bus.submit(["elbow_flexion", "hand"], [POSITION, VELOCITY], [rng.uniform(-0.3, 0.3), 0.0],
                           [0.0, rng.uniform(-0.5, 0.5)])
                time.sleep(rng.uniform(0.005, 0.02))  # commands at random phases of the 5 ms cycle
            latencies = list(bus.latencies)
        finally:
            bus.stop(shutdown="hold")
    print("  " + summary(f"P{arm.bus.protocol:.1f} command -> sync write done", latencies))


class StateListener:
    """Arrival times and header stamps of /bento/joint_states, from the subscriber's thread."""

    def __init__(self) -> None:
        self.arrivals: list = []
        self.stamps: list = []
        self.lock = threading.Lock()

    def __call__(self, msg) -> None:
        with self.lock:
            self.arrivals.append(time.monotonic())
            self.stamps.append(msg.header.stamp.to_sec())

    def clear(self) -> None:
        with self.lock:
            self.arrivals.clear()
            self.stamps.clear()

    def intervals(self) -> tuple:
        with self.lock:
            return np.diff(self.arrivals), np.diff(self.stamps)


def measure_node(tmp: str, loop_rate: float, seconds: float, listener: StateListener) -> tuple:
    """The driver node on the emulated bus at ``loop_rate``: (receive intervals, stamp intervals, CPU)."""
    import rospy

    data = arm_data("bento_arm.yaml", loop_rate=loop_rate, publish_rate=50)
    link = os.path.join(tmp, f"ttyNODE_{int(loop_rate)}")
    config = os.path.join(tmp, f"arm_{int(loop_rate)}.yaml")
    with open(config, "w") as stream:
        yaml.safe_dump(data, stream)
    # The emulator in its own process, as the arm is: it must not share the listener's GIL.
    emulator = subprocess.Popen(
        [sys.executable, "-m", "bento_controller.cli.dynamixel_sim", "--config", config,
         "--link", link, "--return-delay-us", "0"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    try:
        rospy.set_param("/bento_controller/bus", data["bus"])
        rospy.set_param("/bento_controller/joints", data["joints"])
        rospy.set_param("/bento_controller/port", link)
        executable = os.path.join(WORKSPACE, "src", "bento_controller", "nodes", "bento_controller")
        node = subprocess.Popen([sys.executable, executable], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        try:
            wait = time.monotonic() + 30.0
            while not listener.arrivals and time.monotonic() < wait:
                time.sleep(0.05)
            time.sleep(1.0)
            listener.clear()
            cpu0, t0 = process_cpu_seconds(node.pid), time.monotonic()
            time.sleep(seconds)
            cpu = (process_cpu_seconds(node.pid) - cpu0) / (time.monotonic() - t0)
            return (*listener.intervals(), cpu)
        finally:
            node.send_signal(2)
            try:
                node.wait(timeout=15.0)
            except subprocess.TimeoutExpired:
                node.kill()
    finally:
        emulator.terminate()
        emulator.wait(timeout=15.0)


def report_jitter(received: np.ndarray, stamped: np.ndarray, cpu: float) -> None:
    period = 1.0 / 50.0
    print(f"  joint_states at {1.0 / received.mean():.2f} Hz over {received.size} intervals (200 Hz loop)")
    print("  " + summary("|receive interval - 20 ms|", np.abs(received - period)))
    print("  " + summary("|header stamp interval - 20 ms|", np.abs(stamped - period)))
    print(f"  receive interval std {received.std() * 1000.0:.3f} ms, "
          f"stamp interval std {stamped.std() * 1000.0:.3f} ms")
    print(f"  node CPU at a 200 Hz loop: {100.0 * cpu:.1f} % of one core")


def node_checks(tmp: str, seconds: float) -> None:
    """joint_states jitter at 50 Hz (200 Hz loop) and node CPU at a 100 Hz loop, on a private roscore."""
    roscore = PrivateRoscore(tmp, timeout=20.0)
    roscore.attach()
    roscore.start(timeout=20.0)
    try:
        import rospy
        from sensor_msgs.msg import JointState

        rospy.init_node("bench_bento_controller", disable_signals=True)
        listener = StateListener()
        rospy.Subscriber("/bento/joint_states", JointState, listener, queue_size=100, tcp_nodelay=True)
        received, stamped, cpu = measure_node(tmp, 200.0, seconds, listener)
        report_jitter(received, stamped, cpu)
        _, _, cpu = measure_node(tmp, 100.0, seconds, listener)
        print(f"  node CPU at a 100 Hz loop, 50 Hz publishing: {100.0 * cpu:.1f} % of one core")
        rospy.signal_shutdown("benchmark done")
    finally:
        roscore.stop()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="measurement time per case [s]")
    parser.add_argument("--no-node", action="store_true", help="skip the roscore/node measurements")
    args = parser.parse_args()
    print(f"bento_controller benchmark, 5 servos at 1 Mbps on the emulator ({os.cpu_count()} cores; other "
          "processes share the machine)")
    with tempfile.TemporaryDirectory() as tmp:
        print("1. full read + write cycle rate, loop unthrottled (goal: >= 200 cycles/s on P1)")
        for config in ("bento_arm.yaml", "mx2_arm.yaml"):
            for delay in (0, 500):
                cycle_rate(tmp, config, delay, args.seconds)
        print("2. command-to-bus latency, 200 Hz loop")
        for config in ("bento_arm.yaml", "mx2_arm.yaml"):
            command_latency(tmp, config, args.seconds)
        if not args.no_node:
            print("3./4. node: joint_states jitter at 50 Hz (goal < 2 ms), CPU at 100 Hz (goal < 10 %)")
            node_checks(tmp, 2.0 * args.seconds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
