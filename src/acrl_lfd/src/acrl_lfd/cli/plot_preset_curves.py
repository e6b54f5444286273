"""Held-out error against simulated minutes of several sweep output directories, one curve each.

    tools/env.sh python tools/plot_preset_curves.py OUT.png LABEL=SWEEP_DIR[=SETTING_JSON] ...

Each curve is one cell of a sweep (``SETTING_JSON`` picks it, e.g. '{"acrl.alpha_mu": 0.04}'; without
it, every cell of the directory): per joint, the median over the cell's seeds at its held-out
checkpoints, with the quartile band, on a logarithmic error axis; a dotted line marks 20 minutes.
"""

from __future__ import annotations

import glob
import json
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

UPDATE_PERIOD = 0.04  # [s], config/lfd.yaml plant.update_period


def cell_curves(directory: str, want: dict) -> list:
    """(setting, minutes, errors seeds x checkpoints x joints) of every matching cell with results."""
    out = []
    for cell in sorted(glob.glob(os.path.join(directory, "cells", "*", "cell.json"))):
        with open(cell) as f:
            info = json.load(f)
        if any(info["setting"].get(k) != v for k, v in want.items()):
            continue
        errors, steps = [], None
        for path in sorted(glob.glob(os.path.join(os.path.dirname(cell), "seed_*.json"))):
            with open(path) as f:
                result = json.load(f)
            result = result.get("result", result)
            errors.append(np.array(result["test_error"]))
            steps = np.array(result["test_steps"])
        if errors:
            out.append((info["setting"], steps * UPDATE_PERIOD / 60.0, np.array(errors)))
    return out


def errors_at(minutes: np.ndarray, errors: np.ndarray, minute: float, name: str) -> np.ndarray:
    """A cell's errors (seeds x joints) at its checkpoint ``minute``; exits naming ``name`` if it has none."""
    hit = np.flatnonzero(np.isclose(minutes, minute, atol=1e-6))
    if hit.size == 0:
        raise SystemExit(f"{name}: no checkpoint at {minute} min (have {np.round(minutes, 2).tolist()})")
    return errors[:, hit[0], :]


def main(argv: list | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    joints = ["wrist_rotation", "wrist_flexion", "hand"]
    fig, axes = plt.subplots(1, len(joints), figsize=(11, 3.4), sharex=True)
    for arg in argv[1:]:
        label, directory, *rest = arg.split("=", 2)
        for _, minutes, errors in cell_curves(directory, json.loads(rest[0]) if rest else {}):
            q1, median, q3 = np.percentile(errors, [25, 50, 75], axis=0)
            for j, ax in enumerate(axes):
                name = f"{label} ({len(errors)} seeds)"
                line, = ax.plot(minutes, median[:, j], marker="o", ms=3, label=name)
                ax.fill_between(minutes, q1[:, j], q3[:, j], color=line.get_color(), alpha=0.2)
    for j, ax in enumerate(axes):
        ax.set_yscale("log")
        ax.set_title(joints[j])
        ax.set_xlabel("simulated training [min]")
        ax.axvline(20, color="grey", lw=0.8, ls=":")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("held-out error [rad]")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[0], dpi=80)
    return 0


if __name__ == "__main__":
    sys.exit(main())
