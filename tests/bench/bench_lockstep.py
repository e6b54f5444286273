#!/usr/bin/env python3
"""Seeds in lockstep against one run: simulated minutes per wall second per core, study 1.

On the fixture ``tests/bags/demo_train.bag``, in this one process (one core), alternating so that the
machine's load affects both alike: the training loop (``run_training``) with one seed, as ``train`` runs
it, and with a batch of seeds, as a sweep's task runs it, each timed in wall and CPU seconds, without
held-out scoring. Prints simulated minutes per wall second (and per CPU second) of one core for each,
their ratio, and checks that the batch's first seed ended with exactly the single run's errors and
policy. The load average is printed
before and after: other work on the machine inflates both.

Usage: bench_lockstep.py [--minutes 5] [--batch 10 ...] [--repeats 2] [--preset study1]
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

from acrl_lfd.agent.features import Normalizer
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.dataset import load_dataset
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.training.loop import run_training
from acrl_lfd.training.problem import build_problem

BAGS = Path(__file__).resolve().parents[1] / "bags"


def timed(fn, *args, **kwargs):
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn(*args, **kwargs)
    return result, time.perf_counter() - wall, time.process_time() - cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=5.0, help="simulated minutes per run")
    parser.add_argument("--batch", type=int, action="append", help="seeds per batch (default: 10)")
    parser.add_argument("--repeats", type=int, default=2, help="alternating rounds")
    parser.add_argument("--preset", default="study1")
    args = parser.parse_args()
    sizes = args.batch or [10]
    config = load_config("lfd.yaml", None, {"training": {"duration_minutes": args.minutes,
                                                         "test_checkpoints": 0}})
    train = load_dataset([str(BAGS / "demo_train.bag")], config)
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *config["learned_joints"]])
    problem = build_problem(config, args.preset, load_preset(args.preset), train, None,
                            Normalizer.from_config(config, limits), limits)
    print(f"{args.preset} on demo_train.bag, {args.minutes:g} simulated min per run, one process; "
          f"load average {os.getloadavg()}")
    rates: dict = {"single": [], **{b: [] for b in sizes}}
    for _ in range(max(1, args.repeats)):
        [single], wall, cpu = timed(run_training, problem, [0])
        rates["single"].append((args.minutes / wall, args.minutes / cpu))
        for size in sizes:
            batch, wall, cpu = timed(run_training, problem, list(range(size)))
            rates[size].append((args.minutes * size / wall, args.minutes * size / cpu))
            for key in ("window_error", "final_sigma", "late_angles"):
                if not np.array_equal(batch[0][key], single[key]):
                    raise SystemExit(f"the batch's seed 0 differs from the single run in {key}")
    best_single = max(r[0] for r in rates["single"])
    print(f"  one seed:                   {best_single:6.1f} simulated min per wall second "
          f"(CPU: {max(r[1] for r in rates['single']):.1f}); rounds: "
          + ", ".join(f"{r[0]:.1f}" for r in rates["single"]))
    for size in sizes:
        best = max(r[0] for r in rates[size])
        cpu = max(r[1] for r in rates[size])
        print(f"  lockstep, batch of {size:3d}:   {best:6.1f} simulated min per wall second "
              f"(CPU: {cpu:.1f}), {best / best_single:.1f}x the single run; rounds: "
              + ", ".join(f"{r[0]:.1f}" for r in rates[size]))
    print("  the batch's seed 0 equals the single run exactly (window errors, sigma, angles)")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
