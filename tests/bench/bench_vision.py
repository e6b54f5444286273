#!/usr/bin/env python3
"""The vision_features node at 640x480: can it keep up with a 50 frames/s camera, and how late is it?

Two measurements:

* ``core``: the per-frame cost of :class:`acrl_lfd.vision.objects.ObjectDetector` on rendered 640x480 rgb8
  frames (conversion, downscale, HSV, three masks, decision), for downscale factors 1, 2 and 4;
* ``node``: the node on a roscore of its own, fed rendered 640x480 rgb8 frames at 50 frames/s for
  ``--seconds``; prints the frames answered per second, the share of frames answered, and the latency
  from a frame's stamp (set when it is published) to the arrival of its /vision/object, as the
  median, 99th percentile and maximum. The node's queue holds one frame, so a node that falls behind
  drops frames rather than lagging: the answered share is the measure of keeping up.

The machine's load average is printed too, since other work inflates the numbers.

Usage: bench_vision.py [--seconds S] [--rate HZ] [--downscale N ...]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from private_roslaunch import PrivateLaunch, process_cpu_seconds

from acrl_lfd.emulator.camera import CameraScene
from acrl_lfd.vision.config import load_vision_config
from acrl_lfd.vision.objects import ObjectDetector

CONFIG = Path(__file__).resolve().parents[2] / "src" / "acrl_lfd" / "config"
LABELS = ("blue_ball", "red_sponge", "yellow_ball", "none")

LAUNCH = """<launch>
  <node pkg="acrl_lfd" type="vision_features" name="vision_features">
    <remap from="image" to="/camera/image_raw"/>
    <param name="downscale" value="{downscale}"/>
  </node>
</launch>
"""


def frames(count: int, seed: int = 0) -> list:
    scene = CameraScene.from_file(str(CONFIG / "camera_scene.yaml"))
    rng = np.random.default_rng(seed)
    return [(LABELS[k % 4], scene.render(LABELS[k % 4], (k % 9) / 8.0, rng)) for k in range(count)]


def bench_core(downscales: list, repeats: int = 200) -> None:
    config = load_vision_config(CONFIG / "vision.yaml")
    sample = frames(40)
    for factor in downscales:
        detector = ObjectDetector(config, factor)
        times, wrong = [], 0
        for k in range(repeats):
            label, rgb = sample[k % len(sample)]
            start = time.perf_counter()
            detection = detector.detect(rgb, "rgb8")
            times.append(time.perf_counter() - start)
            wrong += detection.object != label
        ms = np.array(times) * 1e3
        print(f"[core] 640x480 rgb8, downscale {factor}: median {np.median(ms):.2f} ms, "
              f"p99 {np.percentile(ms, 99):.2f} ms, max {ms.max():.2f} ms per frame "
              f"(= {1e3 / np.median(ms):.0f} frames/s on one core); {wrong} of {repeats} misclassified")


def bench_node(seconds: float, rate: float, downscale: int) -> int:
    launch = PrivateLaunch("bench_vision.")
    code = 1
    try:
        launch.start(LAUNCH.format(downscale=downscale), "vision.launch")
        code = run_node(seconds, rate, downscale, launch)
    finally:
        launch.close(keep=code != 0)
    return code


def run_node(seconds: float, rate: float, downscale: int, launch: PrivateLaunch) -> int:
    import rosgraph
    import rospy
    from cv_bridge import CvBridge
    from sensor_msgs.msg import Image

    from acrl_lfd.msg import VisionObject

    if not launch.wait_for_master():
        print(f"[node] roscore did not come up; see {launch.log_path}")
        return 1
    rospy.init_node("bench_vision", disable_signals=True)
    bridge = CvBridge()
    messages = []
    for label, rgb in frames(50, seed=1):
        image = bridge.cv2_to_imgmsg(rgb, encoding="rgb8")
        image.header.frame_id = label
        messages.append(image)
    answers: list = []
    lock = threading.Lock()

    def on_object(msg) -> None:
        now = time.time()
        with lock:
            answers.append((now - msg.header.stamp.to_sec(), msg.object == msg.header.frame_id))

    rospy.Subscriber("/vision/object", VisionObject, on_object, queue_size=1000)
    pub = rospy.Publisher("/camera/image_raw", Image, queue_size=1)
    deadline = time.monotonic() + 60.0
    while pub.get_num_connections() == 0:
        if time.monotonic() > deadline:
            print(f"[node] vision_features did not subscribe; see {launch.log_path}")
            return 1
        time.sleep(0.05)
    node_pid = None
    try:
        import xmlrpc.client

        uri = rosgraph.Master("/bench_vision").lookupNode("/vision_features")
        node_pid = xmlrpc.client.ServerProxy(uri).getPid("/bench")[2]
    except Exception:  # the CPU figure is optional
        node_pid = None
    # Warm-up: until the first answer comes back.
    while not answers and time.monotonic() < deadline:
        messages[0].header.stamp = rospy.Time.from_sec(time.time())
        pub.publish(messages[0])
        time.sleep(0.1)
    with lock:
        answers.clear()
    cpu0 = process_cpu_seconds(node_pid) if node_pid else None
    sent, period = 0, 1.0 / rate
    start = time.monotonic()
    next_time = start
    while time.monotonic() - start < seconds:
        image = messages[sent % len(messages)]
        image.header.stamp = rospy.Time.from_sec(time.time())
        pub.publish(image)
        sent += 1
        next_time += period
        time.sleep(max(0.0, next_time - time.monotonic()))
    elapsed = time.monotonic() - start
    time.sleep(0.5)
    cpu = (process_cpu_seconds(node_pid) - cpu0) / elapsed if node_pid else float("nan")
    with lock:
        got = list(answers)
    if not got:
        print("[node] no answers")
        return 1
    latency = np.array([g[0] for g in got]) * 1e3
    correct = sum(g[1] for g in got)
    print(f"[node] 640x480 rgb8 at {sent / elapsed:.1f} frames/s for {elapsed:.0f} s, downscale {downscale}: "
          f"{len(got) / elapsed:.1f} answers/s ({100.0 * len(got) / sent:.1f}% of frames), "
          f"{correct}/{len(got)} correct; latency median {np.median(latency):.1f} ms, "
          f"p99 {np.percentile(latency, 99):.1f} ms, max {latency.max():.1f} ms; node CPU {100 * cpu:.0f}%")
    rospy.signal_shutdown("done")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--rate", type=float, default=50.0)
    parser.add_argument("--downscale", type=int, nargs="+", default=[1, 2, 4])
    parser.add_argument("--node-downscale", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--node-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.node_only:  # one node run per process: rospy connects to one master per process
        return bench_node(args.seconds, args.rate, args.node_downscale[0])
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    bench_core(args.downscale)
    code = 0
    for factor in args.node_downscale:
        code |= subprocess.call([sys.executable, __file__, "--node-only", "--seconds", str(args.seconds),
                                 "--rate", str(args.rate), "--node-downscale", str(factor)])
    return code


if __name__ == "__main__":
    sys.exit(main())
