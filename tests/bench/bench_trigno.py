#!/usr/bin/env python3
"""Benchmark: all 16 Trigno EMG channels at 2 kHz plus ACC, from the emulated base station.

Two paths, each for --duration seconds:

* client: trigno_sim in this process -> loopback TCP -> TrignoStreamer (the node's reader);
* node:   trigno_sim node -> loopback TCP -> trigno node -> /trigno/emg, /trigno/acc -> a subscriber,
  on a private roscore.

The emulator sends its counter signal (every value encodes its sample index and column), so each
received sample is checked: lost samples, misaligned or corrupted values, and each batch's stamp
against the emulator's own sample clock (sample k of a session at start + k / rate). CPU is that of
the reader thread (client path) or of the trigno node process (node path).

    tools/env.sh python tests/bench/bench_trigno.py [--duration 30] [--skip-node] [--skip-client]
"""

from __future__ import annotations

import argparse
import os
import threading
import time
import xmlrpc.client

import numpy as np
from private_roslaunch import PrivateLaunch, emulated_trigno_nodes, process_cpu_seconds, thread_cpu_seconds

from delsys_trigno.client.settings import StreamerConfig
from delsys_trigno.client.streamer import TrignoStreamer
from delsys_trigno.emulator.sensors import sensors_from_config
from delsys_trigno.emulator.sim_signal import COUNTER_AUX_STEP, COUNTER_EMG_STEP, counter_values
from delsys_trigno.emulator.trigno_sim import TrignoSim

# The emulator's counter gives each sensor 9 AUX columns; the ACC port carries the first 3 of them.
ACC_COLUMNS = [9 * s + a for s in range(16) for a in range(3)]
ALL_SENSORS = [{"sensor": n, "type": "D", "mode": 40} for n in range(1, 17)]
EMG_RATE = 2000.0
AUX_RATE = 2 / 0.0135


class Checker:
    """Counts samples and compares every value with the counter pattern of its index."""

    def __init__(self, columns: int, step: float, rate: float, clock_start, column_map=None) -> None:
        self.columns = columns
        self.column_map = column_map  # which counter column each received column carries
        self.step = step
        self.rate = rate
        self.clock_start = clock_start  # callable: the emulator's session start (time of sample 0)
        self.samples = 0
        self.bad_samples = 0
        self.index_gaps = 0
        self.lost = 0
        self.next = None
        self.start_index = None  # first_sample of the first batch seen
        self.stamp_errors: list = []
        self.lock = threading.Lock()

    def batch(self, first: int, rows: np.ndarray, stamp: float) -> None:
        expected = counter_values(np.arange(first, first + len(rows)), self.columns, self.step)
        if self.column_map is not None:
            expected = expected[:, self.column_map]
        bad = int(np.count_nonzero(np.any(np.abs(rows - expected) > self.step / 4, axis=1)))
        with self.lock:
            if self.start_index is None:
                self.start_index = first
            if self.next is not None and first != self.next:
                self.index_gaps += 1
                self.lost += first - self.next
            self.next = first + len(rows)
            self.samples += len(rows)
            self.bad_samples += bad
            start = self.clock_start()
            if start:
                self.stamp_errors.append(stamp - (start + first / self.rate))


def report(path: str, name: str, checker: Checker, sent: int, duration: float, cpu: float) -> None:
    errors_ms = np.abs(np.asarray(checker.stamp_errors)) * 1000.0
    before = checker.start_index or 0  # sent before the first batch was seen
    unaccounted = sent - before - checker.samples - checker.lost
    print(f"[{path}] {name}: {checker.samples} samples received, {sent - before} sent")
    print(
        f"[{path}] {name}: lost {checker.lost} (in {checker.index_gaps} gaps), "
        f"misaligned or corrupt {checker.bad_samples}, unaccounted {unaccounted}"
    )
    if errors_ms.size:
        p50, p99 = np.percentile(errors_ms, [50, 99])
        print(
            f"[{path}] {name}: |stamp - emulator sample clock| p50 {p50:.3f}  p99 {p99:.3f}  "
            f"max {errors_ms.max():.3f} ms  (n={errors_ms.size} batches over {duration:.0f} s)"
        )
    if cpu >= 0:
        print(f"[{path}] CPU {100.0 * cpu / duration:.1f}% of one core over {duration:.0f} s")


def bench_client(duration: float) -> None:
    sim = TrignoSim(sensors=sensors_from_config(ALL_SENSORS), signal="counter").start()
    emg = Checker(16, COUNTER_EMG_STEP, EMG_RATE, lambda: sim.session_start)
    acc = Checker(144, COUNTER_AUX_STEP, AUX_RATE, lambda: sim.session_start, ACC_COLUMNS)

    def on_samples(stream, first, rows, stamp, missed) -> None:
        (emg if stream == "emg" else acc).batch(first, rows, stamp)

    ports = {name: sim.ports[name] for name in ("emg", "acc", "im_emg", "im_aux")}
    config = StreamerConfig(command_port=sim.ports["command"], ports=ports, imu="off")
    streamer = TrignoStreamer(config, on_samples)
    streamer.start()
    while emg.samples == 0:
        time.sleep(0.01)
    native_id = streamer._thread.native_id
    cpu0, t0 = thread_cpu_seconds(native_id), time.monotonic()
    emg.stamp_errors.clear()
    acc.stamp_errors.clear()
    time.sleep(duration)
    cpu = thread_cpu_seconds(native_id) - cpu0
    elapsed = time.monotonic() - t0
    sim.stall(60.0)  # hold the rest back so that everything sent can be read
    time.sleep(0.5)
    sent = dict(sim.frames_sent)
    streamer.stop()
    sim.stop()
    print(f"[client] reader: sessions {streamer.sessions}, EMG stats {vars(streamer.stats['emg'])}")
    report("client", "EMG 16 ch", emg, sent["emg"] * 27, elapsed, cpu)
    report("client", "ACC 48 ch", acc, sent["acc"] * 2, elapsed, -1)


LAUNCH = (
    "<launch>\n"
    + emulated_trigno_nodes(
        '\n    <rosparam param="sensors">{sensors}</rosparam>\n    <param name="signal" value="counter"/>'
    )
    + "</launch>\n"
)


def bench_node(duration: float) -> int:
    launch = PrivateLaunch("bench_trigno.")
    code = 1
    try:
        launch.start(LAUNCH.replace("{sensors}", str(ALL_SENSORS)), "trigno.launch")
        code = run_node(duration, launch)
    finally:
        launch.close(keep=code != 0)
    return code


def run_node(duration: float, launch: PrivateLaunch) -> int:
    import rospy

    from delsys_trigno.msg import AuxBatch, EmgBatch

    if not launch.wait_for_master():
        print(f"[node] roscore did not come up; see {launch.log_path}")
        return 1
    rospy.init_node("bench_trigno", disable_signals=True)
    start = {"t": 0.0}

    def session_start() -> float:
        return start["t"]

    emg = Checker(16, COUNTER_EMG_STEP, EMG_RATE, session_start)
    acc = Checker(144, COUNTER_AUX_STEP, AUX_RATE, session_start, ACC_COLUMNS)

    def on_emg(msg) -> None:
        rows = np.asarray(msg.data, dtype=np.float32).reshape(msg.samples, -1)
        emg.batch(msg.first_sample, rows, msg.header.stamp.to_sec())

    def on_acc(msg) -> None:
        rows = np.asarray(msg.data, dtype=np.float32).reshape(msg.samples, -1)
        acc.batch(msg.first_sample, rows, msg.header.stamp.to_sec())

    subscribers = [
        rospy.Subscriber("/trigno/emg", EmgBatch, on_emg, queue_size=2000),
        rospy.Subscriber("/trigno/acc", AuxBatch, on_acc, queue_size=2000),
    ]
    deadline = time.monotonic() + 60.0
    while emg.samples == 0 or not rospy.has_param("/trigno_sim/session_start"):
        if time.monotonic() > deadline:
            print(f"[node] no EMG from the trigno node; see {launch.log_path}")
            return 1
        time.sleep(0.05)
    start["t"] = float(rospy.get_param("/trigno_sim/session_start"))
    master = xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"])
    _, _, uri = master.lookupNode("/bench_trigno", "/trigno")
    pid = xmlrpc.client.ServerProxy(uri).getPid("/bench_trigno")[2]
    with emg.lock:
        emg.stamp_errors.clear()
    cpu0, t0 = process_cpu_seconds(pid), time.monotonic()
    time.sleep(duration)
    cpu = process_cpu_seconds(pid) - cpu0
    elapsed = time.monotonic() - t0
    time.sleep(0.5)
    for subscriber in subscribers:
        subscriber.unregister()
    time.sleep(0.2)
    # Values are checked against the counter of their first_sample, so the newest index + 1 is what the
    # emulator had sent by then (from sample 0 of its session).
    report("node", "EMG 16 ch", emg, emg.next, elapsed, cpu)
    report("node", "ACC 48 ch", acc, acc.next, elapsed, -1)
    rospy.signal_shutdown("done")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="measurement per path [s]")
    parser.add_argument("--skip-client", action="store_true")
    parser.add_argument("--skip-node", action="store_true")
    args = parser.parse_args()
    print(f"bench_trigno: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    if not args.skip_client:
        bench_client(args.duration)
    code = 0
    if not args.skip_node:
        code = bench_node(args.duration)
    print(f"bench_trigno: load average {os.getloadavg()[0]:.2f} at the end")
    return code


if __name__ == "__main__":
    raise SystemExit(main())
