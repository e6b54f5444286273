#!/usr/bin/env python3
"""Benchmark: one Myo's raw EMG (200 Hz) and IMU (50 Hz) through the emulated BLED112, for 10 minutes.

myo_sim (counter signal) -> pseudo-terminal -> myo_raw -> /myo_emg, /myo_imu -> a subscriber here,
on a private roscore. Every EMG sample and IMU sample carries its own index (the emulator's counter
signal), so each message is checked: lost, repeated or out-of-order samples (and the notifications
they came in: two EMG samples per notification), and its stamp against the emulator's sample clock
(sample k of a connection at its start + k / rate). CPU is that of each node's process.
--client also measures the ROS-free path (emulator and MyoSession in this process, CPU of the
client's reader thread).

    tools/env.sh python tests/bench/bench_myo.py [--duration 600] [--client]
"""

from __future__ import annotations

import argparse
import math
import os
import threading
import time
import xmlrpc.client

import numpy as np
from private_roslaunch import PrivateLaunch, process_cpu_seconds, thread_cpu_seconds

from myo_ros.emulator.signals import counter_imu_index, counter_index

EMG_RATE, IMU_RATE = 200.0, 50.0
GYRO_RAW_PER_RAD_S = 16.0 * 180.0 / math.pi


class Checker:
    """Samples in arrival order, each naming its index: gaps, repeats, and stamp errors."""

    def __init__(self, rate: float, session) -> None:
        self.rate = rate
        self.session = session  # callable: (start time, index of its first sample) or None
        self.samples = 0
        self.lost = 0
        self.gaps = 0
        self.repeated_or_late = 0
        self.first = None
        self.last = None
        self.errors: list = []
        self.lock = threading.Lock()

    def sample(self, index: int, stamp: float) -> None:
        with self.lock:
            if self.first is None:
                self.first = index
            elif index <= self.last:
                self.repeated_or_late += 1
                return
            elif index != self.last + 1:
                self.lost += index - self.last - 1
                self.gaps += 1
            self.last = index
            self.samples += 1
            session = self.session()
            if session is not None:
                start, first = session
                self.errors.append(stamp - (start + (index - first) / self.rate))

    def reset_errors(self) -> None:
        with self.lock:
            self.errors.clear()


def report(path: str, name: str, checker: Checker, per_notification: int, duration: float) -> None:
    sent = (checker.last - checker.first + 1) if checker.first is not None else 0
    print(f"[{path}] {name}: {checker.samples} samples in order of {sent} sent over {duration:.0f} s; "
          f"lost {checker.lost} samples = {checker.lost // per_notification} notifications "
          f"(in {checker.gaps} gaps), repeated or out of order {checker.repeated_or_late}")
    errors = np.abs(np.asarray(checker.errors)) * 1000.0
    if errors.size:
        p50, p99 = np.percentile(errors, [50, 99])
        print(f"[{path}] {name}: |stamp - emulator sample clock| p50 {p50:.3f}  p99 {p99:.3f}  "
              f"max {errors.max():.3f} ms  (n={errors.size} messages)")


def imu_index(angular_velocity) -> int:
    return counter_imu_index([v * GYRO_RAW_PER_RAD_S for v in angular_velocity[:2]])


# --- ROS-free path -----------------------------------------------------------------------------------

def bench_client(duration: float) -> None:
    from myo_ros.client.session import MyoSession, SessionConfig
    from myo_ros.emulator.dongle_sim import DongleSim
    from myo_ros.emulator.signals import make_source

    sim = DongleSim(make_source("counter")).start()

    def session_of(first_attr: str):
        def get():
            start = sim.session_start
            return None if start is None else (start, getattr(sim, first_attr))
        return get

    emg = Checker(EMG_RATE, session_of("session_first_emg"))
    imu = Checker(IMU_RATE, session_of("session_first_imu"))

    class Sink:
        def emg(self, first_index, samples, stamps, moving):
            for pods, stamp in zip(samples, stamps):
                emg.sample(counter_index(pods), stamp)

        def imu(self, index, sample, stamp):
            imu.sample(imu_index(sample.angular_velocity), stamp)

        def classifier(self, event, stamp):
            pass

        def state(self, state, detail):
            print(f"[client] session: {state} {detail}")

    session = MyoSession(SessionConfig(port=sim.device, emg_mode="raw"), Sink())
    session.start()
    while emg.samples == 0 or imu.samples == 0:
        time.sleep(0.01)
    reader = session._dongle._reader.native_id
    emg.reset_errors()
    imu.reset_errors()
    cpu0, t0 = thread_cpu_seconds(reader), time.monotonic()
    time.sleep(duration)
    cpu = thread_cpu_seconds(reader) - cpu0
    elapsed = time.monotonic() - t0
    session.stop()
    sim.stop()
    report("client", "EMG", emg, 2, elapsed)
    report("client", "IMU", imu, 1, elapsed)
    print(f"[client] session counted lost EMG {session.emg.lost}, IMU {session.imu_counter.lost}; "
          f"reader thread CPU {100.0 * cpu / elapsed:.1f}% of one core")


# --- through ROS -------------------------------------------------------------------------------------

LAUNCH = """<launch>
  <node pkg="myo_ros" type="myo_sim" name="myo_sim">
    <rosparam command="load" file="$(find myo_ros)/config/myo_sim.yaml"/>
    <param name="signal" value="counter"/>
  </node>
  <node pkg="myo_ros" type="myo_raw" name="myo_raw">
    <rosparam command="load" file="$(find myo_ros)/config/myo_raw.yaml"/>
    <param name="port_param" value="/myo_sim/device"/>
    <param name="emg_mode" value="raw"/>
  </node>
</launch>
"""


def bench_node(duration: float) -> int:
    launch = PrivateLaunch("bench_myo.")
    code = 1
    try:
        launch.start(LAUNCH, "myo.launch")
        code = run_node(duration, launch)
    finally:
        launch.close(keep=code != 0)
    return code


def node_pid(caller: str, node: str) -> int:
    master = xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"])
    _, _, uri = master.lookupNode(caller, node)
    return xmlrpc.client.ServerProxy(uri).getPid(caller)[2]


def run_node(duration: float, launch: PrivateLaunch) -> int:
    import rospy
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import Imu

    from myo_ros.msg import EmgArray

    if not launch.wait_for_master():
        print(f"[node] roscore did not come up; see {launch.log_path}")
        return 1
    rospy.init_node("bench_myo", disable_signals=True)
    session = {"emg": None, "imu": None}
    emg, imu = Checker(EMG_RATE, lambda: session["emg"]), Checker(IMU_RATE, lambda: session["imu"])
    latest = {}

    def on_emg(msg) -> None:
        emg.sample(counter_index(msg.data), msg.header.stamp.to_sec())

    def on_imu(msg) -> None:
        g = msg.angular_velocity
        imu.sample(imu_index((g.x, g.y)), msg.header.stamp.to_sec())

    def on_diagnostics(msg) -> None:
        for status in msg.status:
            if status.name.startswith("myo_raw"):
                latest.update({kv.key: kv.value for kv in status.values}, level=status.level)

    subscribers = [rospy.Subscriber("/myo_emg", EmgArray, on_emg, queue_size=4000),
                   rospy.Subscriber("/myo_imu", Imu, on_imu, queue_size=1000),
                   rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics, queue_size=10)]
    deadline = time.monotonic() + 60.0
    while emg.samples == 0 or imu.samples == 0 or not rospy.has_param("/myo_sim/session_start"):
        if time.monotonic() > deadline:
            print(f"[node] no data from myo_raw; see {launch.log_path}")
            return 1
        time.sleep(0.05)
    start = float(rospy.get_param("/myo_sim/session_start"))
    session["emg"] = (start, int(rospy.get_param("/myo_sim/session_first_emg")))
    session["imu"] = (start, int(rospy.get_param("/myo_sim/session_first_imu")))
    pids = {name: node_pid("/bench_myo", f"/{name}") for name in ("myo_raw", "myo_sim")}
    emg.reset_errors()
    imu.reset_errors()
    cpu0 = {name: process_cpu_seconds(pid) for name, pid in pids.items()}
    t0 = time.monotonic()
    time.sleep(duration)
    cpu = {name: process_cpu_seconds(pid) - cpu0[name] for name, pid in pids.items()}
    elapsed = time.monotonic() - t0
    time.sleep(1.0)  # what is in flight arrives; the newest index is what had been sent by then
    for subscriber in subscribers:
        subscriber.unregister()
    report("node", "EMG /myo_emg", emg, 2, elapsed)
    report("node", "IMU /myo_imu", imu, 1, elapsed)
    print(f"[node] myo_raw diagnostics: level {latest.get('level')}, "
          f"lost EMG {latest.get('lost EMG samples')}, lost IMU {latest.get('lost IMU samples')}, "
          f"connections {latest.get('connections')}, "
          f"skipped bytes {latest.get('skipped bytes')}")
    for name, seconds in cpu.items():
        print(f"[node] {name} CPU {100.0 * seconds / elapsed:.1f}% of one core over {elapsed:.0f} s")
    rospy.signal_shutdown("done")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=600.0, help="measurement per path [s]")
    parser.add_argument("--client", action="store_true", help="also measure the ROS-free client path")
    args = parser.parse_args()
    print(f"bench_myo: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    if args.client:
        bench_client(args.duration)
    code = bench_node(args.duration)
    print(f"bench_myo: load average {os.getloadavg()[0]:.2f} at the end")
    return code


if __name__ == "__main__":
    raise SystemExit(main())
