"""Does a candidate reach a baseline's final held-out error early? Per joint, with the seeds' uncertainty.

    tools/env.sh python tools/goal_check.py [--early 20] [--final 45] [--draws 2000] \
        BASELINE_DIR[=SETTING_JSON] CANDIDATE_DIR[=SETTING_JSON]

Each argument picks one cell of a sweep output directory (as in plot_preset_curves.py). Per joint it
prints the baseline's median over its seeds at ``--final`` minutes, the candidate's at ``--early`` and at
``--final``, and, for each comparison, the difference of the medians (candidate - baseline) with a 90 %
bootstrap interval over the seeds of both cells. A medians' difference whose interval holds 0 cannot be
told from no difference with these seeds: with 5 seeds the interval is typically a few thousandths of a
radian wide, as wide as the differences between settings near the error floor.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from acrl_lfd.cli.plot_preset_curves import cell_curves, errors_at

JOINTS = ["wrist_rotation", "wrist_flexion", "hand"]


def one_cell(arg: str) -> tuple:
    directory, *rest = arg.split("=", 1)
    cells = cell_curves(directory, json.loads(rest[0]) if rest else {})
    if len(cells) != 1:
        raise SystemExit(f"{arg}: {len(cells)} matching cells, give a setting that picks one")
    return cells[0]


def median_difference(a: np.ndarray, b: np.ndarray, draws: int, rng: np.random.Generator) -> tuple:
    """Median(a) - median(b) per joint and its 5th and 95th bootstrap percentiles."""
    ia = rng.integers(0, len(a), size=(draws, len(a)))
    ib = rng.integers(0, len(b), size=(draws, len(b)))
    boot = np.median(a[ia], axis=1) - np.median(b[ib], axis=1)
    return np.median(a, axis=0) - np.median(b, axis=0), np.percentile(boot, [5, 95], axis=0)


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
    (_, b_min, b_err), (_, c_min, c_err) = one_cell(argv[0]), one_cell(argv[1])
    base = errors_at(b_min, b_err, final, argv[0])
    cand_early, cand_final = errors_at(c_min, c_err, early, argv[1]), errors_at(c_min, c_err, final, argv[1])
    rng = np.random.default_rng(0)
    print(f"baseline {len(base)} seeds, candidate {len(cand_early)} seeds; medians [rad], "
          "difference candidate - baseline with its 90 % bootstrap interval")
    comparisons = [(f"candidate {early:g} min", cand_early), (f"candidate {final:g} min", cand_final)]
    for j, joint in enumerate(JOINTS):
        parts = [f"{joint:15s} baseline {final:g} min {np.median(base[:, j]):.4f}"]
        for label, values in comparisons:
            diff, (lo, hi) = median_difference(values, base, draws, rng)
            verdict = "below" if hi[j] < 0 else "above" if lo[j] > 0 else "level"
            parts.append(f"{label} {np.median(values[:, j]):.4f} ({diff[j]:+.4f}, "
                         f"[{lo[j]:+.4f}, {hi[j]:+.4f}] {verdict})")
        print(" | ".join(parts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
