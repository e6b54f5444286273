#!/usr/bin/env python3
"""Benchmark: glove sample to JointCommand latency of the glove teleoperation chain, on its real transports.

glove_sim (emulated CyberTouch II, 100 Hz, pty) -> cyberglove_server (this benchmark's child process,
loopback TCP) -> cyberglove -> /cyberglove/calibrated/joint_states -> bento_cyberglove ->
/bento/joint_command, on a private roscore, once with the server and bento_cyberglove at 25 Hz and once
at the glove's 100 Hz. Measured per rate:

* age of each glove sample when its joint state reaches a subscriber, and when the JointCommand made
  from it does. Both carry the sample's stamp: the server's reception of the glove record, mapped to
  ROS time by the cyberglove node with the least delay it has seen, so the stamp ages are the delay
  above that least one. Server and nodes share this machine's monotonic clock, so the least delay
  itself is known too (the node's clock offset in /diagnostics minus the true offset between the
  wall and monotonic clocks) and is added back: "from the server reading the record" is the whole
  latency;
* the sustained rates of both topics over the run, and the glove records the server read;
* CPU of each process (glove_sim, cyberglove_server, cyberglove, bento_cyberglove), % of one core.

Nothing leaves loopback.

    tools/env.sh python tests/bench/bench_cyberglove.py [--duration 20] [--rates 25 100]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import threading
import time
import xmlrpc.client

import numpy as np
import yaml
from private_roslaunch import PrivateLaunch, process_cpu_seconds
from rospkg import RosPack

from bento_common.waiting import wait_for

LAUNCH = """<launch>
  <node pkg="cyberglove" type="glove_sim" name="glove_sim">
    <rosparam command="load" file="$(find cyberglove)/config/glove_sim.yaml"/>
    <param name="link" value="{link}"/>
  </node>
  <node pkg="cyberglove" type="cyberglove" name="cyberglove">
    <rosparam command="load" file="$(find cyberglove)/config/cyberglove.yaml"/>
    <param name="host" value="127.0.0.1"/>
    <param name="port" value="0"/>
    <param name="port_file" value="{port_file}"/>
    <param name="expected_rate" value="{rate}"/>
    <param name="retry_max" value="0.5"/>
  </node>
  <node pkg="bento_controller" type="bento_cyberglove" name="bento_cyberglove">
    <param name="config_file" value="{mapping}"/>
    <param name="arm_config" value="$(find bento_controller)/config/bento_arm.yaml"/>
  </node>
</launch>
"""


def summary(name: str, values_s) -> str:
    ms = np.asarray(values_s) * 1000.0
    if ms.size == 0:
        return f"{name:<46} no samples"
    p50, p99 = np.percentile(ms, [50, 99])
    return f"{name:<46} n={ms.size:<6d} p50 {p50:6.2f}  p99 {p99:6.2f}  max {ms.max():6.2f} ms"


def node_pid(name: str) -> int:
    import rosgraph

    uri = rosgraph.Master("/bench_cyberglove").lookupNode(name)
    return int(xmlrpc.client.ServerProxy(uri).getPid("/bench_cyberglove")[2])


def run_rate(rate: float, duration: float) -> int:
    launch = PrivateLaunch(f"bench_cyberglove_{rate:g}.")
    link = os.path.join(launch.work, "glove")
    port_file = os.path.join(launch.work, "port")
    packages = RosPack()
    preset = os.path.join(packages.get_path("bento_controller"), "config", "bento_cyberglove.yaml")
    with open(preset) as stream:
        mapping = yaml.safe_load(stream)
    mapping["rate"] = rate
    mapping_file = os.path.join(launch.work, "bento_cyberglove.yaml")
    with open(mapping_file, "w") as out:
        yaml.safe_dump(mapping, out)
    calibration = os.path.join(packages.get_path("cyberglove"), "config", "calibration", "glove_sim.cal")
    server = None
    code = 1
    try:
        launch.start(LAUNCH.format(link=link, port_file=port_file, rate=rate, mapping=mapping_file))
        if not launch.wait_for_master():
            print(f"roscore did not come up; see {launch.log_path}")
            return 1
        wait_for(lambda: os.path.islink(link), "glove_sim's pty link", timeout=60)
        server = subprocess.Popen(
            [sys.executable, "-m", "cyberglove.cli.cyberglove_server", "--glove", link,
             "--calibration", calibration, "--host", "127.0.0.1", "--port", "0", "--port-file", port_file,
             "--rate", str(rate), "--log-level", "warning"])
        code = measure(rate, duration, server.pid)
    finally:
        if server is not None:
            server.terminate()
            server.wait(30)
        launch.close(keep=code != 0)
    return code


def measure(rate: float, duration: float, server_pid: int) -> int:
    import rospy
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState

    from bento_controller.msg import JointCommand

    rospy.init_node("bench_cyberglove", disable_signals=True)
    offsets: list = []

    def on_diagnostics(msg) -> None:
        for status in msg.status:
            if status.name.startswith("cyberglove:"):
                value = {kv.key: kv.value for kv in status.values}.get("clock offset [s]", "-")
                if value != "-":
                    offsets.append(float(value))

    rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics, queue_size=50)
    lock = threading.Lock()
    recording = threading.Event()
    state_ages, command_ages = [], []
    counts = {"states": 0, "commands": 0}

    def on_state(msg) -> None:
        now = rospy.get_time()
        if recording.is_set():
            with lock:
                state_ages.append(now - msg.header.stamp.to_sec())
                counts["states"] += 1

    def on_command(msg) -> None:
        now = rospy.get_time()
        if recording.is_set():
            with lock:
                command_ages.append(now - msg.header.stamp.to_sec())
                counts["commands"] += 1

    states = rospy.Subscriber("/cyberglove/calibrated/joint_states", JointState, on_state, queue_size=200,
                              tcp_nodelay=True)
    commands = rospy.Subscriber("/bento/joint_command", JointCommand, on_command, queue_size=200,
                                tcp_nodelay=True)
    seen: list = []
    probe = rospy.Subscriber("/bento/joint_command", JointCommand, seen.append, queue_size=10)
    try:
        wait_for(lambda: len(seen) >= 10, "JointCommands from the chain", timeout=90)
    except AssertionError as error:
        print(f"  {error}")
        return 1
    probe.unregister()
    pids = {"glove_sim": node_pid("/glove_sim"), "cyberglove_server": server_pid,
            "cyberglove": node_pid("/cyberglove"), "bento_cyberglove": node_pid("/bento_cyberglove")}
    cpu0 = {name: process_cpu_seconds(pid) for name, pid in pids.items()}
    wall0 = time.monotonic()
    recording.set()
    time.sleep(duration)  # the measurement window itself, not a wait for an event
    recording.clear()
    wall = time.monotonic() - wall0
    cpu = {name: (process_cpu_seconds(pid) - cpu0[name]) / wall for name, pid in pids.items()}
    wait_for(lambda: offsets, "the cyberglove node's clock offset in /diagnostics", timeout=30)
    least_delay = offsets[-1] - (time.time() - time.monotonic())
    states.unregister()
    commands.unregister()
    rospy.signal_shutdown("measured")

    print(f"rate {rate:g} Hz (server records and bento_cyberglove commands), glove 100 Hz, {wall:.0f} s run")
    print(f"  least delay server -> cyberglove node (hidden by the stamps, added below): "
          f"{least_delay * 1000.0:.2f} ms")
    with lock:
        print("  " + summary("record read -> /cyberglove/calibrated/joint_states",
                             np.asarray(state_ages) + least_delay))
        print("  " + summary("record read -> /bento/joint_command", np.asarray(command_ages) + least_delay))
        print(f"  sustained: joint states {counts['states'] / wall:6.2f} Hz, "
              f"JointCommands {counts['commands'] / wall:6.2f} Hz")
    print("  CPU [% of one core]: " + ", ".join(f"{name} {value * 100.0:.1f}" for name, value in cpu.items()))
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="measurement per rate [s]")
    parser.add_argument("--rates", type=float, nargs="+", default=[25.0, 100.0], help="rates to run [Hz]")
    parser.add_argument("--one-rate", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one_rate is not None:
        return run_rate(args.one_rate, args.duration)
    print("Glove -> JointCommand (glove_sim -> cyberglove_server -> cyberglove -> bento_cyberglove; "
          "loopback, shared machine)")
    code = 0
    for rate in args.rates:
        # Each rate on its own roscore, in its own process: rospy allows one init_node per process.
        code |= subprocess.call([sys.executable, __file__, "--one-rate", str(rate),
                                 "--duration", str(args.duration)])
    return code


if __name__ == "__main__":
    sys.exit(main())
