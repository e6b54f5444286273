#!/usr/bin/env python3
"""Benchmark: EMG to JointCommand latency of the EMG control chain, on its real transports.

trigno_sim (emulated base station, loopback TCP) -> trigno -> /trigno/emg -> bento_trigno ->
/bento/joint_command, on a private roscore. Measured:

* age of each EMG batch's newest sample when the batch reaches a subscriber of /trigno/emg;
* age of the newest EMG sample behind each JointCommand (its header stamp) when the command is received:
  the EMG-to-command latency, whose goal is one 13.5 ms frame plus the command period;
* bento_trigno's own hop: from a batch reaching this process to the command computed from it arriving
  (waiting for the command tick, processing, one more ROS hop);
* onset latency: from asking the emulator for a biceps contraction to the first non-zero command
  (the emulator applies it from its next frame, so this includes up to one frame of waiting);
* CPU use of the bento_trigno process.

    tools/env.sh python tests/bench/bench_bento_trigno.py [--duration 30] [--steps 20]
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
import time
import xmlrpc.client

import numpy as np
from private_roslaunch import PrivateLaunch, emulated_trigno_nodes, process_cpu_seconds
from rospkg import RosPack

from bento_controller.mapping.emg_config import load_mapping, save_mapping

FRAME_S = 27 / 2000.0
BICEPS_AND_TRICEPS = [1, 2, 3, 4]

LAUNCH = (
    "<launch>\n"
    + emulated_trigno_nodes()
    + """  <node pkg="bento_controller" type="bento_trigno" name="bento_trigno">
    <param name="config_file" value="{config_file}"/>
  </node>
</launch>
"""
)


def summary(name: str, values_s) -> str:
    ms = np.asarray(values_s) * 1000.0
    if ms.size == 0:
        return f"{name:<44} no samples"
    p50, p95, p99 = np.percentile(ms, [50, 95, 99])
    return (
        f"{name:<44} n={ms.size:<6d} mean {ms.mean():6.2f}  p50 {p50:6.2f}  p95 {p95:6.2f}  "
        f"p99 {p99:6.2f}  max {ms.max():6.2f} ms"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="steady-state measurement [s]")
    parser.add_argument("--steps", type=int, default=20, help="contraction onsets to time")
    parser.add_argument("--activation", type=float, default=0.2, help="biceps activation while measuring")
    parser.add_argument("--rate", type=float, default=None, help="command rate [Hz] (default: the preset's)")
    args = parser.parse_args()

    launch = PrivateLaunch("bench_bento_trigno.")
    preset = os.path.join(RosPack().get_path("bento_controller"), "config", "bento_trigno.yaml")
    mapping = load_mapping(preset)
    if args.rate is not None:
        mapping.rate = args.rate
    args.rate = mapping.rate
    config_file = os.path.join(launch.work, "bento_trigno.yaml")
    save_mapping(config_file, mapping)
    code = 1
    try:
        launch.start(LAUNCH.replace("{config_file}", config_file), "chain.launch")
        code = run(args, launch)
    finally:
        launch.close(keep=code != 0)
    return code


class ChainProbe:
    """What this process sees of the chain: EMG batches, elbow commands, and the emulated biceps."""

    def __init__(self, set_activation) -> None:
        self.set_activation = set_activation
        self.lock = threading.Lock()
        self.emg_ages: list = []
        self.command_ages: list = []
        self.command_times: list = []
        self.hops: list = []
        self.arrivals: dict = {}  # newest-sample time [us] -> when that batch reached this process
        self.recording = threading.Event()

    def on_emg(self, msg) -> None:
        now = time.time()
        if self.recording.is_set():
            newest = msg.header.stamp.to_sec() + (msg.samples - 1) / msg.rate
            with self.lock:
                self.emg_ages.append(now - newest)
                self.arrivals[round(newest * 1e6)] = now

    def on_command(self, msg) -> None:
        now = time.time()
        if "elbow_flexion" not in msg.name:
            return
        velocity = msg.velocity[msg.name.index("elbow_flexion")]
        with self.lock:
            self.command_times.append((now, velocity))
            if self.recording.is_set() and velocity != 0.0:
                self.command_ages.append(now - msg.header.stamp.to_sec())
                arrived = self.arrivals.get(round(msg.header.stamp.to_sec() * 1e6))
                if arrived is not None:
                    self.hops.append(now - arrived)

    def activate(self, level: float) -> None:
        reply = self.set_activation(sensors=BICEPS_AND_TRICEPS, levels=[level, level, 0.0, 0.0])
        if not reply.success:
            raise RuntimeError(reply.message)

    def wait_velocity(self, predicate, timeout: float) -> float | None:
        """When the first elbow command from now on that ``predicate`` accepts was received."""
        end = time.monotonic() + timeout
        with self.lock:
            seen = len(self.command_times)
        while time.monotonic() < end:
            with self.lock:
                fresh = self.command_times[seen:]
                seen = len(self.command_times)
            for received, velocity in fresh:
                if predicate(velocity):
                    return received
            time.sleep(0.001)
        return None

    def onsets(self, steps: int) -> list:
        """Contraction onset to the first non-zero command, ``steps`` times from rest."""
        onsets = []
        for _ in range(steps):
            self.activate(0.0)
            if self.wait_velocity(lambda v: v == 0.0, 10.0) is None:
                break
            time.sleep(0.3 + np.random.uniform(0.0, FRAME_S))
            start = time.time()
            self.activate(0.5)
            received = self.wait_velocity(lambda v: v > 0.0, 10.0)
            if received is not None:
                onsets.append(received - start)
        return onsets


def run(args, launch: PrivateLaunch) -> int:
    import rosgraph
    import rospy

    from bento_controller.msg import JointCommand
    from delsys_trigno.msg import EmgBatch
    from delsys_trigno.srv import SetActivation

    if not launch.wait_for_master():
        print(f"roscore did not come up; see {launch.log_path}")
        return 1
    rospy.init_node("bench_bento_trigno", disable_signals=True)
    rospy.wait_for_service("/trigno_sim/set_activation", timeout=60.0)
    probe = ChainProbe(rospy.ServiceProxy("/trigno_sim/set_activation", SetActivation))
    rospy.Subscriber("/trigno/emg", EmgBatch, probe.on_emg, queue_size=100, tcp_nodelay=True)
    rospy.Subscriber("/bento/joint_command", JointCommand, probe.on_command, queue_size=100, tcp_nodelay=True)

    probe.activate(args.activation)
    if probe.wait_velocity(lambda v: v > 0.0, 60.0) is None:
        print(f"no elbow command from the chain; see {launch.log_path}")
        return 1
    uri = rosgraph.Master("/bench_bento_trigno").lookupNode("/bento_trigno")
    bento_pid = int(xmlrpc.client.ServerProxy(uri).getPid("/bench")[2])
    cpu0, wall0 = process_cpu_seconds(bento_pid), time.monotonic()
    probe.recording.set()
    time.sleep(args.duration)
    probe.recording.clear()
    cpu = (process_cpu_seconds(bento_pid) - cpu0) / (time.monotonic() - wall0)
    report(args, probe, probe.onsets(args.steps), cpu)
    return 0


def report(args, probe: ChainProbe, onsets: list, cpu: float) -> None:
    rate = args.rate
    print(
        "EMG -> JointCommand latency (trigno_sim -> trigno -> bento_trigno, loopback, shared 2-core machine)"
    )
    print(
        f"  command period {1000.0 / rate:.1f} ms, EMG frame {FRAME_S * 1000.0:.1f} ms, "
        f"{args.duration:.0f} s run"
    )
    with probe.lock:
        print("  " + summary("EMG newest-sample age at /trigno/emg", probe.emg_ages))
        print("  " + summary("EMG newest-sample age at /bento/joint_command", probe.command_ages))
        print("  " + summary("bento_trigno hop: EMG batch -> its command", probe.hops))
    print("  " + summary("contraction onset -> first non-zero command", onsets))
    goal = FRAME_S + 1.0 / rate
    with probe.lock:
        ages = probe.command_ages
        within = np.mean(np.asarray(ages) <= goal) * 100.0 if ages else 0.0
    print(f"  goal: under {goal * 1000.0:.1f} ms (one frame + one command period): {within:.1f}% of commands")
    print(f"  bento_trigno CPU: {cpu * 100.0:.1f}% of one core")


if __name__ == "__main__":
    sys.exit(main())
