"""preset_table: per joint the median held-out error of sweep cells at chosen simulated minutes.

    preset_table [--minutes 20,45] LABEL=SWEEP_DIR[=SETTING_JSON] ...

One line per matching cell (``SETTING_JSON`` as in plot_preset_curves picks cells): its setting, the
number of seeds, and at each of the minutes the per-joint medians (rotation / flexion / hand) and their
mean. The minutes must be held-out checkpoints of the runs (``training.test_checkpoints``).
"""

from __future__ import annotations

import json
import sys

from acrl_lfd.cli import print_lines
from acrl_lfd.config import load_config
from acrl_lfd.study.readouts import medians_at


def table_lines(args: list, minutes: list) -> list:
    """One line per cell matched by each ``LABEL=SWEEP_DIR[=SETTING_JSON]`` of ``args``."""
    period = float(load_config("lfd.yaml")["plant"]["update_period"])
    lines = []
    for arg in args:
        label, directory, *rest = arg.split("=", 2)
        want = json.loads(rest[0]) if rest else {}
        for setting, seeds, medians in medians_at(directory, want, minutes, period):
            cells = [f"{m:g} min: " + " / ".join(f"{v:.3f}" for v in med) + f" ({med.mean():.3f})"
                     for m, med in medians.items()]
            lines.append(f"{label} {json.dumps(setting, sort_keys=True)} [{seeds} seeds] | "
                         + " | ".join(cells))
    return lines


def main(argv: list | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    minutes = [20.0, 45.0]
    if argv[:1] == ["--minutes"]:
        minutes, argv = [float(m) for m in argv[1].split(",")], argv[2:]
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    return print_lines("preset_table", lambda: table_lines(argv, minutes))


if __name__ == "__main__":
    sys.exit(main())
