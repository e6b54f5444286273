"""demo: learn from a demonstration and compare with reactive control, end to end, in about 2 minutes.

    python -m acrl_lfd.demo [--out out/demo] [--bags tests/bags] [--runs 4] [--minutes 45]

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
import time
from typing import Any

from acrl_lfd.config import load_config
from acrl_lfd.lfd.bags import BagError
from acrl_lfd.lfd.evaluation import evaluate
from acrl_lfd.lfd.experiment import train_and_report
from acrl_lfd.lfd.reporting import table, transfer_table
from acrl_lfd.subject.recording import write_session
from acrl_lfd.subject.virtual_subject import VirtualSubject

#: The demonstration sessions: fixture file name and how the virtual subject makes it (see
#: tests/bags/README.md, which gives the same sessions as synthesize_demonstration command lines).
SESSIONS = {
    "train": ("demo_train.bag", {"session": {"duration": 120.0, "seed": 1}}),
    "test": ("demo_test.bag", {"session": {"duration": 45.0, "seed": 2}}),
    "later_day": ("demo_later_day.bag", {"session": {"duration": 45.0, "seed": 3}, "sensors": {"gain": 0.7}}),
}


def session_bags(fixtures: str, out_dir: str, quiet: bool) -> dict[str, str]:
    """Each session's bag: the fixture if present, otherwise synthesized into ``out_dir``."""
    lfd = load_config("lfd.yaml")
    paths = {}
    for name, (filename, override) in SESSIONS.items():
        fixture = os.path.join(fixtures, filename)
        if os.path.isfile(fixture):
            paths[name] = fixture
            continue
        path = os.path.join(out_dir, "bags", filename)
        if not quiet:
            print(f"synthesizing {path}", file=sys.stderr)
        session = VirtualSubject(load_config("subject.yaml", None, override), lfd).synthesize()
        write_session(session, path, lfd["topics"])
        paths[name] = path
    return paths


def run_demo(
    out_dir: str, fixtures: str, runs: int, minutes: float, workers: int, quiet: bool
) -> dict[str, Any]:
    started = time.time()
    bags = session_bags(fixtures, out_dir, quiet)
    config = load_config(
        "lfd.yaml", None, {"training": {"preset": "study1", "runs": runs, "duration_minutes": minutes}}
    )
    summary = train_and_report([bags["train"]], bags["test"], out_dir, config, workers, quiet)
    later = evaluate(
        summary["policies"], [bags["later_day"]], os.path.join(out_dir, "later_day"), quiet=quiet
    )
    return {"bags": bags, "train": summary, "later_day": later, "wall_seconds": time.time() - started}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="demo", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=os.path.join("out", "demo"), help="output directory")
    parser.add_argument("--bags", default=os.path.join("tests", "bags"), help="directory of the fixture bags")
    parser.add_argument("--runs", type=int, default=4, help="independent runs (seeds)")
    parser.add_argument("--minutes", type=float, default=45.0, help="simulated training time per run [min]")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="parallel processes")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    args = parser.parse_args(argv)
    try:
        result = run_demo(args.out, args.bags, args.runs, args.minutes, max(1, args.workers), args.quiet)
    except (BagError, ValueError, OSError) as error:  # ConfigError and PolicyError are ValueErrors
        print(f"demo: {error}", file=sys.stderr)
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
