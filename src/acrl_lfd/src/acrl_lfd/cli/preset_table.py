"""Held-out error of sweep cells at chosen simulated minutes: per joint, the median over each cell's seeds.

    tools/env.sh python tools/preset_table.py [--minutes 20,45] LABEL=SWEEP_DIR[=SETTING_JSON] ...

One line per matching cell (``SETTING_JSON`` as in plot_preset_curves.py picks cells): its setting, the
number of seeds, and at each of the minutes the per-joint medians (rotation / flexion / hand) and their
mean. The minutes must be held-out checkpoints of the runs (``training.test_checkpoints``).
"""

from __future__ import annotations

import json
import sys

import numpy as np

from acrl_lfd.cli.plot_preset_curves import cell_curves, errors_at


def rows(label: str, directory: str, want: dict, minutes: list) -> list:
    """(label, setting, seeds, {minute: per-joint medians}) of every matching cell."""
    out = []
    for setting, at, errors in cell_curves(directory, want):
        medians = {}
        for minute in minutes:
            medians[minute] = np.median(errors_at(at, errors, minute, directory), axis=0)
        out.append((label, setting, len(errors), medians))
    return out


def main(argv: list | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    minutes = [20.0, 45.0]
    if argv[:1] == ["--minutes"]:
        minutes, argv = [float(m) for m in argv[1].split(",")], argv[2:]
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    for arg in argv:
        label, directory, *rest = arg.split("=", 2)
        want = json.loads(rest[0]) if rest else {}
        for name, setting, seeds, medians in rows(label, directory, want, minutes):
            cells = [f"{m:g} min: " + " / ".join(f"{v:.3f}" for v in med) + f" ({med.mean():.3f})"
                     for m, med in medians.items()]
            print(f"{name} {json.dumps(setting, sort_keys=True)} [{seeds} seeds] | " + " | ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
