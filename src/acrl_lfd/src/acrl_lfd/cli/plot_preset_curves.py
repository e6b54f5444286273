"""plot_preset_curves: held-out error against simulated minutes of sweep cells, one curve each.

    plot_preset_curves OUT.png LABEL=SWEEP_DIR[=SETTING_JSON] ...

Each curve is one cell of a sweep (``SETTING_JSON`` picks it, e.g. '{"acrl.alpha_mu": 0.04}'; without
it, every cell of the directory): per joint, the median over the cell's seeds at its held-out
checkpoints, with the quartile band, on a logarithmic error axis; a dotted line marks 20 minutes.
"""

from __future__ import annotations

import json
import sys

from acrl_lfd.cli import print_lines
from acrl_lfd.config import load_config
from acrl_lfd.study.plots import preset_curves
from acrl_lfd.study.readouts import cell_curves


def draw(out: str, args: list) -> list:
    """The figure of the cells each ``LABEL=SWEEP_DIR[=SETTING_JSON]`` of ``args`` picks, drawn to ``out``;
    nothing to print."""
    config = load_config("lfd.yaml")
    period = float(config["plant"]["update_period"])
    curves = []
    for arg in args:
        label, directory, *rest = arg.split("=", 2)
        want = json.loads(rest[0]) if rest else {}
        curves += [(label, minutes, errors) for _, minutes, errors in cell_curves(directory, want, period)]
    preset_curves(curves, list(config["learned_joints"]), out)
    return []


def main(argv: list | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    return print_lines("plot_preset_curves", lambda: draw(argv[0], argv[1:]))


if __name__ == "__main__":
    sys.exit(main())
