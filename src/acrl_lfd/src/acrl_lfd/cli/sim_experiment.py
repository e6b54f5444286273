"""sim_experiment: the whole experiment in simulation: record, check, train, deploy, score.

    python -m acrl_lfd.cli.sim_experiment [--out out/demo] [--record 120] [--held-out 30] [--deploy 60]
                                      [--seed 1] [--preset study1] [--minutes 45]

Records a demonstration of the live virtual subject through the emulated hardware and the real drivers
(record_demonstration.launch sim:=true), checks it (check_demonstration), trains one policy on it
offline (train, its last --held-out seconds held out), deploys that policy on the emulated arm with the
subject as the user (deploy.launch sim:=true), and prints per joint the deployed error beside reactive
control, the training and held-out errors, and the recorded rates and gaps. Every ROS process runs on a
private roscore on a free port. Exit status 0 on success, 1 when a phase fails (the reason is printed),
130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import os
import sys

from acrl_lfd.demonstrations.bags import BagError
from acrl_lfd.experiments.simulated import ExperimentError, Settings, SimExperiment, report
from bento_common.launcher import LaunchError, StopRequest, on_signals, raise_stop_requested, restore


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sim_experiment", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=os.path.join("out", "demo"), help="output directory")
    parser.add_argument("--record", type=float, default=120.0, help="seconds of demonstration recorded")
    parser.add_argument("--held-out", type=float, default=30.0,
                        help="its last seconds, held out from training and scored by train (0: none)")
    parser.add_argument("--deploy", type=float, default=60.0, help="seconds of deployment recorded")
    parser.add_argument("--seed", type=int, default=1,
                        help="the subject's seed while demonstrating (deployment: seed + 1)")
    parser.add_argument("--preset", default="study1", help="learning preset (config/learning.yaml)")
    parser.add_argument("--minutes", type=float, default=45.0, help="simulated training time [min]")
    return parser


def say(message: str) -> None:
    print(f"[sim_experiment] {message}", flush=True)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    settings = Settings(out=args.out, record_seconds=args.record, held_out_seconds=args.held_out,
                        deploy_seconds=args.deploy, seed=args.seed, preset=args.preset, minutes=args.minutes)
    previous = on_signals(raise_stop_requested)
    try:
        experiment = SimExperiment(settings, say)
        result = experiment.run()
    except StopRequest as signal_name:
        print(f"sim_experiment: stopped by {signal_name}; every process it started has been stopped",
              file=sys.stderr)
        return 130
    except (ExperimentError, LaunchError, BagError, ValueError, OSError) as error:  # ConfigError, PolicyError
        print(f"sim_experiment: {error}", file=sys.stderr)
        return 1
    finally:
        restore(previous)
    print(report(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
