"""The offline experiment: learn from a demonstration and compare with reactive control, on the fixture
sessions (or the same sessions synthesized when the fixtures are absent), with no ROS process running.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any

from acrl_lfd.config import load_config
from acrl_lfd.experiments.held_out import train_and_report
from acrl_lfd.scoring.evaluation import evaluate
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


def run_offline_experiment(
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
