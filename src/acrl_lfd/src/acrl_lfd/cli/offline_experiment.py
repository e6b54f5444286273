"""offline_experiment: learn from a demonstration and compare with reactive control, offline.

    offline_experiment [--out out/demo] [--bags tests/bags] [--runs 4] [--minutes 45]

1. the demonstration: the fixture bags (a training session, a held-out test session of the same day and
   a session of a later day with a different EMG gain), or, if they are not there, the same sessions
   synthesized by the virtual subject;
2. trains the study-1 preset (independent runs in parallel) on the training session;
3. scores the policies on the held-out session and on the later day;
4. prints per joint the ACRL test error, the reactive error and their ratio, and the plots' paths.
"""

from __future__ import annotations

import argparse
import os
import sys

from acrl_lfd.demonstrations.bags import BagError
from acrl_lfd.experiments.offline import run_offline_experiment
from acrl_lfd.scoring.reporting import table, transfer_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="offline_experiment", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=os.path.join("out", "demo"), help="output directory")
    parser.add_argument("--bags", default=os.path.join("tests", "bags"), help="directory of the fixture bags")
    parser.add_argument("--runs", type=int, default=4, help="independent runs (seeds)")
    parser.add_argument("--minutes", type=float, default=45.0, help="simulated training time per run [min]")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="parallel processes")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    args = parser.parse_args(argv)
    try:
        result = run_offline_experiment(
            args.out, args.bags, args.runs, args.minutes, max(1, args.workers), args.quiet
        )
    except (BagError, ValueError, OSError) as error:  # ConfigError and PolicyError are ValueErrors
        print(f"offline_experiment: {error}", file=sys.stderr)
        return 2
    train = result["train"]
    throughput = train["throughput"]["simulated_minutes_per_wall_second_per_run"]
    print()
    print(
        f"Learning from demonstration: {train['runs']} runs of {train['preset']}, "
        f"{train['simulated_minutes']:.0f} simulated minutes each on {train['demonstration_seconds']:.0f} s "
        f"of demonstration ({throughput:.1f} simulated min per wall second per run)"
    )
    print()
    print(f"Held-out test ({os.path.basename(result['bags']['test'])}), median over runs:")
    print(table(train))
    print()
    print(f"Later day ({os.path.basename(result['bags']['later_day'])}, other EMG gain), median over runs:")
    print(transfer_table(result["later_day"]))
    print()
    print("Plots:")
    for path in train["plots"] + result["later_day"]["plots"]:
        print("  " + path)
    print(f"Metrics: {train['files'][0]}")
    print(f"Done in {result['wall_seconds']:.0f} s.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
