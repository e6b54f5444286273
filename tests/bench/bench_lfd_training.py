#!/usr/bin/env python3
"""Offline training throughput: simulated minutes of learning per wall second, on the fixture bags.

One run (in this process, no held-out scoring) of each preset on ``tests/bags/demo_train.bag`` for the
simulated duration, timed end to end (tile coding, the three learners, the plant and the loop), plus the
same loop with the learners replaced by a fixed action to show the pipeline's own per-step overhead.
Prints wall and CPU seconds, simulated minutes per wall second, microseconds per 3-joint step and the
load average (other work on the machine inflates the numbers).

Usage: bench_lfd_training.py [--minutes 45] [--preset study1 ...]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from acrl_lfd.config import load_config
from acrl_lfd.dataset import load_dataset
from acrl_lfd.features import Normalizer, arm_joint_limits
from acrl_lfd.presets import load_preset
from acrl_lfd.tiles import TileCoder
from acrl_lfd.training import _Observer, build_problem, make_plant, run_training

BAG = Path(__file__).resolve().parents[1] / "bags" / "demo_train.bag"


def overhead_per_step(problem, steps: int) -> float:
    """Seconds per step of the loop without learning: state building, tile coding input, plant, errors."""
    coder = TileCoder.from_config(problem.preset["tiles"])
    observer = _Observer(problem, coder)
    observer._code = lambda obs: obs  # no tile coding: the learners' side is measured by the full run
    plant = make_plant(problem, problem.train_targets)
    data, targets = problem.train_signals, problem.train_targets
    n = targets.shape[0]
    rewards = np.empty(len(problem.joints))
    actions = np.zeros(len(problem.joints))
    positions = plant.positions
    began = time.perf_counter()
    i = 0
    for _ in range(steps):
        np.subtract(positions, targets[i], out=rewards)
        np.abs(rewards, out=rewards)
        observer.features(data[i], positions)
        plant.advance(actions)
        i = i + 1 if i + 1 < n else 0
    return (time.perf_counter() - began) / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=45.0)
    parser.add_argument("--preset", action="append", help="preset(s) to run (default: study1, study2)")
    args = parser.parse_args()
    presets = args.preset or ["study1", "study2"]
    config = load_config(
        "lfd.yaml", None, {"training": {"duration_minutes": args.minutes, "test_checkpoints": 0}}
    )
    data = load_dataset([str(BAG)], config)
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *config["learned_joints"]])
    normalizer = Normalizer.from_config(config, limits)
    print(f"{BAG.name}: {data.duration:.0f} s of demonstration; load average {os.getloadavg()}")
    for name in presets:
        problem = build_problem(config, name, load_preset(name), data, None, normalizer, limits)
        wall, cpu = time.perf_counter(), time.process_time()
        result = run_training(problem, run=0, seed=0)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        steps = result["steps"]
        overhead = overhead_per_step(problem, min(steps, 20000))
        print(
            f"{name}: {args.minutes:.0f} simulated min ({steps} 3-joint steps) in {wall:.1f} s wall, "
            f"{cpu:.1f} s CPU: "
            f"{args.minutes / wall:.1f} simulated min per wall second, {wall / steps * 1e6:.0f} us per step "
            f"(loop, state and plant without learning: {overhead * 1e6:.1f} us per step)"
        )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
