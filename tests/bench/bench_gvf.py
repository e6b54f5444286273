#!/usr/bin/env python3
"""GVF updates per step against the 40 ms budget: 3, 100 and 1000 GVFs on one shared tile coding.

The Horde of nexting predicted thousands of signals in real time; this measures what the gvf node does
on each tick for N GVFs that read the same four state signals (one tile coding of 32 tilings + bias per
update, one TD(lambda) group of N learners with the Chapter 5 parameters): coding, N TD updates and the
normalized read-out. The signals follow a reaching rhythm with noise, so traces and weights change as in
use. Prints the median, 99th percentile and maximum update time and the share of the 40 ms budget, with
the machine's load average (other work inflates the numbers).

Usage: bench_gvf.py [--gvfs N ...] [--steps S]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

try:
    import acrl_lfd  # noqa: F401
except ImportError:  # run from a source checkout without the workspace sourced
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "src" / "acrl_lfd" / "src"))

from acrl_lfd.prediction.config import load_horde_spec, parse_horde_spec
from acrl_lfd.prediction.horde_set import PredictionSet
from acrl_lfd.prediction.signals import SignalBoard

BUDGET = 0.040  # s: the learning update period of the stack
CONFIG = Path(__file__).resolve().parents[2] / "src" / "acrl_lfd" / "config" / "gvf.yaml"
TARGETS = ("wrist_rotation", "wrist_flexion", "hand")


def spec_with(count: int):
    """The shipped GVF file with ``count`` GVFs: copies of its three, all on the same signals."""
    base = load_horde_spec(CONFIG)
    import yaml

    with open(CONFIG) as f:
        data = yaml.safe_load(f)
    gvfs = data["gvfs"]
    data["gvfs"] = [
        dict(gvfs[k % len(gvfs)], name=f"{gvfs[k % len(gvfs)]['name']}_{k}") for k in range(count)
    ]
    limits = {s.joint: s.range for s in base.signals.values() if s.joint}
    return parse_horde_spec(data, str(CONFIG), limits)


def run(count: int, steps: int) -> tuple:
    spec = spec_with(count)
    horde = PredictionSet(spec)
    board = SignalBoard(spec)
    rng = np.random.default_rng(0)
    period = spec.update_period
    times = np.empty(steps)
    for k in range(steps):
        t = k * period
        phase = 2 * np.pi * t / 6.0
        obj = 1 + (int(t // 6.0) % 3)
        board.on_joint_state(
            "/bento/joint_states", t, ["elbow_flexion"], [0.2 + 0.4 * np.sin(phase)], [0.4 * np.cos(phase)]
        )
        board.on_joint_state(
            "/lfd/targets",
            t,
            list(TARGETS),
            [0.3 * obj * np.sin(phase), 0.2 * np.sin(phase + 1), 0.5 + 0.4 * np.sin(phase)],
            [],
        )
        board.on_object("/vision/object", t, obj)
        board.on_emg("/myo_emg", t, rng.normal(0, 20, (2, 8)))
        start = time.perf_counter()
        horde.update(board)
        horde.normalized()
        times[k] = time.perf_counter() - start
    groups = len(horde.groups)
    return times[steps // 10 :], groups  # the first tenth warms up the traces


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--gvfs", type=int, nargs="+", default=[3, 100, 1000])
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; budget {BUDGET * 1e3:.0f} ms")
    for count in args.gvfs:
        steps = args.steps if count <= 100 else max(300, args.steps // 4)
        times, groups = run(count, steps)
        ms = times * 1e3
        print(
            f"{count:5d} GVFs ({groups} coding/update): median {np.median(ms):.2f} ms, "
            f"p99 {np.percentile(ms, 99):.2f} ms, max {ms.max():.2f} ms per update "
            f"= {100 * np.median(times) / BUDGET:.1f}% of the budget (median), "
            f"{1e3 * np.median(times) / count:.3f} ms per GVF"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
