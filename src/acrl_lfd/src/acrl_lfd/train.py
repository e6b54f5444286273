"""train: learn ACRL policies offline from demonstration bags and score them on held-out data.

    train TRAIN.bag [TRAIN2.bag ...] --test TEST.bag [--preset study1] [--minutes 45] [--runs 10]
          [--workers N] [--seed 0] [--out DIR] [--config lfd.yaml] [--quiet]

Writes to DIR: ``policy_runNN.npz`` (one per run), ``metrics.json`` and ``metrics.csv`` (error per joint
per window, quartiles over runs, reactive beside them), ``learning.png`` (Fig. 3.6) and
``trajectories.png`` (Fig. 3.7).
"""

from __future__ import annotations

import argparse
import copy
import os
import sys
import time
from typing import Any, Sequence

import numpy as np

from acrl_lfd import plots
from acrl_lfd.bags import BagError
from acrl_lfd.config import ConfigError, load_config
from acrl_lfd.dataset import Dataset, load_dataset
from acrl_lfd.features import Normalizer, arm_joint_limits
from acrl_lfd.presets import load_preset
from acrl_lfd.progress import ProgressBar
from acrl_lfd.reporting import print_outputs, representative_run, summarize, table, write_summary
from acrl_lfd.training import build_problem, reactive_baseline, run_all


def _log(quiet: bool, message: str) -> None:
    if not quiet:
        print(message, file=sys.stderr)


def train_and_report(
    train_bags: Sequence[str],
    test_bag: str | None,
    out_dir: str,
    config: dict[str, Any],
    workers: int,
    quiet: bool = False,
) -> dict[str, Any]:
    """The whole offline-learning run: read, train every seed, score, write files; returns the summary."""
    training = config["training"]
    _log(quiet, "reading {}".format(", ".join(train_bags)))
    train = load_dataset(train_bags, config)
    test: Dataset | None = None
    if test_bag is not None:
        _log(quiet, f"reading held-out {test_bag}")
        test = load_dataset([test_bag], config)
    for note in train.notes + (test.notes if test is not None else []):
        _log(quiet, "  " + note)
    joints = list(config["learned_joints"])
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *joints])
    normalizer = Normalizer.from_config(config, limits)
    preset_name = str(training["preset"])
    preset = load_preset(preset_name)
    metadata = {
        "config": copy.deepcopy(config),
        "normalization": normalizer.to_dict(),
        "joint_limits": {j: list(limits[j]) for j in joints},
        "training_bags": [os.path.basename(p) for p in train_bags],
        "test_bag": None if test_bag is None else os.path.basename(test_bag),
    }
    problem = build_problem(config, preset_name, preset, train, test, normalizer, limits, metadata)
    runs = int(training["runs"])
    if runs < 1:
        raise ConfigError(f"training.runs must be >= 1, got {runs}")
    seeds = [int(training["seed"]) + r for r in range(runs)]
    os.makedirs(out_dir, exist_ok=True)
    policy_paths = [os.path.join(out_dir, f"policy_run{r:02d}.npz") for r in range(runs)]
    _log(
        quiet,
        f"training {runs} run(s) of {preset_name} for {problem.total_steps * problem.period / 60.0:.1f} "
        f"simulated minutes on {train.duration:.1f} s of demonstration, {workers} worker(s)",
    )
    bar = ProgressBar(problem.total_steps * runs, label="train", enabled=not quiet)
    started = time.time()
    results = run_all(problem, seeds, policy_paths, workers, progress=bar.update)
    bar.close()
    wall = time.time() - started
    reactive = reactive_baseline(problem)
    summary = summarize(joints, problem.period, problem.window_steps, results, reactive)
    summary["preset"] = preset_name
    summary["wall_seconds_total"] = wall
    summary["workers"] = workers
    summary["training_bags"] = list(train_bags)
    summary["test_bag"] = test_bag
    summary["demonstration_seconds"] = train.duration
    summary["notes"] = train.notes + (test.notes if test is not None else [])
    summary["policies"] = policy_paths
    summary["files"] = write_summary(summary, out_dir)

    pick = representative_run(results)
    best = results[pick]
    traj = best["early_angles"].shape[0]
    n = problem.train_targets.shape[0]
    early_idx = np.arange(traj) % n
    late_idx = (best["late_start"] + np.arange(traj)) % n
    panels = [
        {
            "title": "early in training",
            "target": problem.train_targets[early_idx],
            "achieved": best["early_angles"],
            "reactive": reactive["train_angles"][early_idx],
        },
        {
            "title": "late in training (%.0f min)" % (problem.total_steps * problem.period / 60.0),
            "target": problem.train_targets[late_idx],
            "achieved": best["late_angles"],
            "reactive": reactive["train_angles"][late_idx],
        },
    ]
    if test is not None and best["test_angles"] is not None:
        m = min(traj, problem.test_targets.shape[0])
        panels.append(
            {
                "title": "held-out test",
                "target": problem.test_targets[:m],
                "achieved": best["test_angles"][:m],
                "reactive": reactive["test_angles"][:m],
            }
        )
    summary["plots"] = [
        plots.learning_curves(
            summary,
            os.path.join(out_dir, "learning.png"),
            title=f"{preset_name}: mean absolute angular error over learning",
        ),
        plots.trajectories(
            joints,
            problem.period,
            panels,
            os.path.join(out_dir, "trajectories.png"),
            title=f"{preset_name}, run {pick}: target, ACRL and reactive",
        ),
    ]
    summary["representative_run"] = pick
    write_summary(summary, out_dir)
    return summary


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="train", description=__doc__.split("\n\n")[0])
    parser.add_argument("bags", nargs="+", help="training demonstration bag(s), played in this order")
    parser.add_argument("--test", help="held-out demonstration bag to score on")
    parser.add_argument("--preset", help="learning preset (config/learning.yaml), default from lfd.yaml")
    parser.add_argument("--minutes", type=float, help="simulated training time [min]")
    parser.add_argument("--runs", type=int, help="independent runs (seeds)")
    parser.add_argument("--seed", type=int, help="seed of the first run")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="parallel processes")
    parser.add_argument("--servo-lag", type=float, help="plant servo lag time constant [s]")
    parser.add_argument("--config", help="YAML merged over config/lfd.yaml")
    parser.add_argument("--out", default=os.path.join("out", "train"), help="output directory")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    return parser


def config_from_args(args: argparse.Namespace) -> dict[str, Any]:
    override: dict[str, Any] = {"training": {}, "plant": {}}
    for key, name in (
        ("preset", "preset"),
        ("minutes", "duration_minutes"),
        ("runs", "runs"),
        ("seed", "seed"),
    ):
        value = getattr(args, key)
        if value is not None:
            override["training"][name] = value
    if args.servo_lag is not None:
        override["plant"]["servo_lag"] = args.servo_lag
    return load_config("lfd.yaml", args.config, override)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        config = config_from_args(args)
        summary = train_and_report(args.bags, args.test, args.out, config, max(1, args.workers), args.quiet)
    except (BagError, ConfigError, ValueError, OSError, KeyError) as error:
        print(f"train: {error}", file=sys.stderr)
        return 2
    throughput = summary["throughput"]["simulated_minutes_per_wall_second_per_run"]
    print(
        f"{summary['runs']} run(s), {summary['simulated_minutes']:.1f} simulated min each, {throughput:.1f} "
        f"simulated min per wall second per run, {summary['wall_seconds_total']:.1f} s in total"
    )
    if summary["test"]:
        print(table(summary))
    print_outputs(summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
