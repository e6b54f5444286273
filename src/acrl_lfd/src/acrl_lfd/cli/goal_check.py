"""goal_check: does a candidate reach a baseline's final held-out error early? Per joint, with seed noise.

    goal_check [--early 20] [--final 45] [--draws 2000] \
        BASELINE_DIR[=SETTING_JSON] CANDIDATE_DIR[=SETTING_JSON]

Each argument picks one cell of a sweep output directory (as in plot_preset_curves). Per joint it prints
the baseline's median over its seeds at ``--final`` minutes, the candidate's at ``--early`` and at
``--final``, and, for each comparison, the difference of the medians (candidate - baseline) with a 90 %
bootstrap interval over the seeds of both cells. A medians' difference whose interval holds 0 cannot be
told from no difference with these seeds: with 5 seeds the interval is typically a few thousandths of a
radian wide, as wide as the differences between settings near the error floor. The minutes are held-out
checkpoints of the runs (config/lfd.yaml ``training.test_checkpoints``; ``plant.update_period`` turns
their steps into minutes).
"""

from __future__ import annotations

import json
import sys

import numpy as np

from acrl_lfd.cli import print_lines
from acrl_lfd.config import load_config
from acrl_lfd.study.readouts import cell_curves, errors_at, median_difference


def one_cell(arg: str, update_period: float) -> tuple:
    """The one cell ``DIR[=SETTING_JSON]`` names; a ValueError when it names none or several."""
    directory, *rest = arg.split("=", 1)
    cells = cell_curves(directory, json.loads(rest[0]) if rest else {}, update_period)
    if len(cells) != 1:
        raise ValueError(f"{arg}: {len(cells)} matching cells, give a setting that picks one")
    return cells[0]


def compare(baseline: str, candidate: str, early: float, final: float, draws: int) -> list:
    """The lines goal_check prints for ``baseline`` against ``candidate``."""
    config = load_config("lfd.yaml")
    period, joints = float(config["plant"]["update_period"]), list(config["learned_joints"])
    (_, b_min, b_err), (_, c_min, c_err) = one_cell(baseline, period), one_cell(candidate, period)
    base = errors_at(b_min, b_err, final, baseline)
    cand_early = errors_at(c_min, c_err, early, candidate)
    cand_final = errors_at(c_min, c_err, final, candidate)
    rng = np.random.default_rng(0)
    lines = [f"baseline {len(base)} seeds, candidate {len(cand_early)} seeds; medians [rad], "
             "difference candidate - baseline with its 90 % bootstrap interval"]
    comparisons = [(f"candidate {early:g} min", cand_early), (f"candidate {final:g} min", cand_final)]
    for j, joint in enumerate(joints):
        parts = [f"{joint:15s} baseline {final:g} min {np.median(base[:, j]):.4f}"]
        for label, values in comparisons:
            diff, (lo, hi) = median_difference(values, base, draws, rng)
            verdict = "below" if hi[j] < 0 else "above" if lo[j] > 0 else "level"
            parts.append(f"{label} {np.median(values[:, j]):.4f} ({diff[j]:+.4f}, "
                         f"[{lo[j]:+.4f}, {hi[j]:+.4f}] {verdict})")
        lines.append(" | ".join(parts))
    return lines


def main(argv: list | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    options = {"--early": 20.0, "--final": 45.0, "--draws": 2000}
    while argv[:1] and argv[0] in options:
        options[argv[0]] = type(options[argv[0]])(argv[1])
        argv = argv[2:]
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    early, final, draws = options["--early"], options["--final"], int(options["--draws"])
    return print_lines("goal_check", lambda: compare(argv[0], argv[1], early, final, draws))


if __name__ == "__main__":
    sys.exit(main())
