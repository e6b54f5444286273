"""evaluate: score stored policies on another demonstration session (the thesis's Fig. 3.8 transfer).

    evaluate POLICY.npz [POLICY.npz ...] --bag LATER.bag [--bag ...] [--out DIR] [--action mean|sample]

The bag is read and normalized exactly as in training (the configuration stored in the policy), the
frozen policies drive the simulated joints through it, and their error is compared with reactive control
on the same data. Writes ``evaluation.json``, ``evaluation.csv``, ``transfer.png`` and
``transfer_trajectories.png`` to DIR.
"""

from __future__ import annotations

import argparse
import os
import sys

from acrl_lfd.demonstrations.bags import BagError
from acrl_lfd.scoring.evaluation import evaluate
from acrl_lfd.scoring.reporting import print_outputs, transfer_table


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="evaluate", description=__doc__.split("\n\n")[0])
    parser.add_argument("policies", nargs="+", help="policy files written by train")
    parser.add_argument("--bag", action="append", required=True, help="demonstration bag to score on")
    parser.add_argument("--out", default=os.path.join("out", "evaluate"), help="output directory")
    parser.add_argument(
        "--action",
        choices=("mean", "sample"),
        default="mean",
        help="the frozen policy's action: its mean, or a sample",
    )
    parser.add_argument("--quiet", action="store_true")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        summary = evaluate(args.policies, args.bag, args.out, args.action, args.quiet)
    except (BagError, ValueError, OSError, KeyError) as error:  # ConfigError and PolicyError are ValueErrors
        print(f"evaluate: {error}", file=sys.stderr)
        return 2
    print(transfer_table(summary))
    print_outputs(summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
