#!/usr/bin/env python3
"""Offline training throughput on the fixture bags, and the trained policy's error against reactive control.

One run (in this process) of each preset on ``tests/bags/demo_train.bag`` for the simulated duration, timed
end to end (tile coding, the three learners, the plant and the loop) in wall and CPU seconds, plus the same
loop with the learners replaced by a fixed action to show the pipeline's own per-step overhead. The policy
of the run is then scored on the held-out ``tests/bags/demo_test.bag`` (deterministic actions, as deployed)
beside reactive control. The load average is printed before and after: other work on the machine inflates
wall times, and on a shared 2-core machine CPU times too, though less.

Usage: bench_lfd_training.py [--minutes 45] [--preset study1 ...]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from acrl_lfd.agent.features import Normalizer, reward
from acrl_lfd.agent.policy import Policy
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.dataset import load_dataset
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.training.loop import play_policy, run_training
from acrl_lfd.training.plant import JointPlant
from acrl_lfd.training.problem import Problem, build_problem, make_plant, reactive_baseline

BAGS = Path(__file__).resolve().parents[1] / "bags"


def overhead_per_step(problem: Problem, steps: int) -> float:
    """Seconds per step of the loop without learning or tile coding: reward, errors, state rows, plant."""
    plant: JointPlant = make_plant(problem, problem.train_targets)
    data, targets = problem.train_signals, problem.train_targets
    n = targets.shape[0]
    joints = len(problem.joints)
    rewards, err_sum, obs = np.empty(joints), np.zeros(joints), np.empty((joints, 4))
    actions = np.zeros(joints)
    positions = plant.positions
    began = time.perf_counter()
    i = 0
    for _ in range(steps):
        reward(targets[i], positions, out=rewards)
        err_sum -= rewards
        obs[:, :3] = data[i]
        obs[:, 3] = positions
        plant.advance(actions)
        i = i + 1 if i + 1 < n else 0
    return (time.perf_counter() - began) / steps


def held_out_error(problem: Problem, policy_path: str) -> tuple[np.ndarray, np.ndarray]:
    """Mean absolute error per joint of the stored policy's mean actions and of reactive control."""
    policy = Policy.load(policy_path)
    angles = play_policy(problem, policy.coder, policy.learners, problem.test_signals, problem.test_targets)
    reactive = reactive_baseline(problem)["test_error"].mean(axis=0)
    return np.abs(problem.test_targets - angles).mean(axis=0), reactive


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=45.0)
    parser.add_argument("--preset", action="append", help="preset(s) to run (default: study1, study2)")
    args = parser.parse_args()
    presets = args.preset or ["study1", "study2"]
    config = load_config(
        "lfd.yaml", None, {"training": {"duration_minutes": args.minutes, "test_checkpoints": 0}}
    )
    train = load_dataset([str(BAGS / "demo_train.bag")], config)
    test = load_dataset([str(BAGS / "demo_test.bag")], config)
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *config["learned_joints"]])
    normalizer = Normalizer.from_config(config, limits)
    print(f"demo_train.bag: {train.duration:.0f} s of demonstration; load average {os.getloadavg()}")
    for name in presets:
        preset = load_preset(name)
        problem = build_problem(config, name, preset, train, None, normalizer, limits)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "policy.npz")
            wall, cpu = time.perf_counter(), time.process_time()
            [result] = run_training(problem, [0], [0], [path])
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            scoring = build_problem(config, name, preset, train, test, normalizer, limits)
            acrl, reactive = held_out_error(scoring, path)
        steps = result["steps"]
        overhead = overhead_per_step(problem, min(steps, 20000))
        print(
            f"{name}: {args.minutes:.0f} simulated min ({steps} 3-joint steps) in {wall:.1f} s wall, "
            f"{cpu:.1f} s CPU: {args.minutes / wall:.1f} simulated min per wall second "
            f"({args.minutes / cpu:.1f} per CPU second), {wall / steps * 1e6:.0f} us per step "
            f"(loop, reward and plant without learning or coding: {overhead * 1e6:.1f} us per step)"
        )
        for joint, a, r in zip(problem.joints, acrl, reactive):
            print(f"  held-out {joint:<15} ACRL {a:.4f} rad, reactive {r:.4f} rad, ratio {a / r:.2f}")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
