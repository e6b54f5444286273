"""train: learn ACRL policies offline from demonstration bags and score them on held-out data.

    train TRAIN.bag [TRAIN2.bag ...] --test TEST.bag [TEST2.bag ...] [--preset study1] [--minutes 45]
          [--runs 10] [--workers N] [--seed 0] [--out DIR] [--config lfd.yaml] [--quiet]

Writes to DIR: ``policy_runNN.npz`` (one per run), ``metrics.json`` and ``metrics.csv`` (error per joint
per window, quartiles over runs, reactive beside them), ``learning.png`` (Fig. 3.6) and
``trajectories.png`` (Fig. 3.7).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.bags import BagError
from acrl_lfd.experiments.held_out import train_and_report
from acrl_lfd.scoring.reporting import print_outputs, table


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="train", description=__doc__.split("\n\n")[0])
    parser.add_argument("bags", nargs="+", help="training demonstration bag(s), played in this order")
    parser.add_argument(
        "--test", nargs="+", help="held-out demonstration bag(s) to score on, read as one recording"
    )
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
    except (BagError, ValueError, OSError, KeyError) as error:  # ConfigError and PolicyError are ValueErrors
        print(f"train: {error}", file=sys.stderr)
        return 2
    throughput = summary["throughput"]["simulated_minutes_per_wall_second_per_run"]
    print(
        f"{summary['runs']} run(s), {summary['simulated_minutes']:.1f} simulated min each, {throughput:.1f} "
        f"simulated min per wall second per run, {summary['wall_seconds_total']:.1f} s in total"
    )
    if summary["test"]:
        print(table(summary))
    for run in summary.get("time_at_limit", {}).get("long_runs", []):
        print(
            f"run {run['run']} (seed {run['seed']}): {run['joint']} at a limit "
            f"{100 * run['last_window']:.0f} % of the last training window, "
            f"{100 * run['test']:.0f} % of the test session"
        )
    print_outputs(summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
