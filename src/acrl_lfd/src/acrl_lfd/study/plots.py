"""The sweep's figures: error against each swept parameter, and the learning curves of the best cells.

The error of a run is its final held-out test error averaged over the learned joints (the last
training window's when the sweep has no test bag); bands are the quartiles over the seeds.
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.figures import pyplot

MAX_LINES = 6  # lines per parameter plot; with more combinations of the other parameters, the best ones


def _numeric(values: list) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _label(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else (v if isinstance(v, str) else json.dumps(v))


def parameter_plots(table: Mapping[str, Any], out_dir: str) -> list:
    """``error_vs_<parameter>.png`` for each swept parameter: one line per training set and setting of
    the other parameters (median over seeds, quartile band)."""
    plt = pyplot()
    cells = [c for c in table["cells"] if c["median"] is not None]
    names = list(table["parameters"])
    paths = []
    for name in names:
        others = [n for n in names if n != name]
        groups: dict = {}
        for c in cells:
            tag = (tuple(json.dumps(c["setting"][n], sort_keys=True) for n in others), "+".join(c["train"]))
            groups.setdefault(tag, []).append(c)
        lines = sorted(groups.items(), key=lambda item: min(c["median"] for c in item[1]))[:MAX_LINES]
        values = [c["setting"][name] for c in cells]
        numeric = _numeric(values)
        fig, ax = plt.subplots(figsize=(7, 4.2))
        categories = sorted({json.dumps(v, sort_keys=True) for v in values})
        for (other_values, train), members in lines:
            members = sorted(members, key=lambda c: c["setting"][name] if numeric
                             else categories.index(json.dumps(c["setting"][name], sort_keys=True)))
            x = [c["setting"][name] if numeric else categories.index(json.dumps(c["setting"][name],
                                                                                sort_keys=True))
                 for c in members]
            label = ", ".join(f"{n}={_label(json.loads(v))}" for n, v in zip(others, other_values))
            if len(table["spec"]["train"]) > 1:
                label = f"{label} ({os.path.basename(train)})" if label else os.path.basename(train)
            ax.plot(x, [c["median"] for c in members], marker="o", label=label or None)
            ax.fill_between(x, [c["q25"] for c in members], [c["q75"] for c in members], alpha=0.2)
        if numeric and min(values) > 0 and max(values) / min(values) >= 10:
            ax.set_xscale("log")
        if not numeric:
            ax.set_xticks(range(len(categories)))
            ax.set_xticklabels([_label(json.loads(v)) for v in categories], rotation=20, fontsize=7)
        score = cells[0]["score"] if cells else "test_mean"
        ax.set_xlabel(name)
        ax.set_ylabel(("final held-out" if score == "test_mean" else "last training window")
                      + " error [rad], mean over joints")
        ax.set_title(f"{table['spec']['preset']}: error vs {name} (median, quartiles over seeds)")
        if any(line.get_label() and not line.get_label().startswith("_") for line in ax.get_lines()):
            ax.legend(fontsize=7)
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        path = os.path.join(out_dir, f"error_vs_{name.replace('.', '_')}.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def best_learning_curves(table: Mapping[str, Any], out_dir: str, count: int = 3) -> str | None:
    """``best_learning_curves.png``: the training error per window (mean over joints; median and
    quartiles over seeds) and the held-out checkpoints of the ``count`` best cells."""
    cells = sorted((c for c in table["cells"] if c["median"] is not None), key=lambda c: c["median"])[:count]
    if not cells:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.4))
    for c in cells:
        label = ", ".join(f"{n}={_label(v)}" for n, v in c["setting"].items())
        window = np.asarray(c["window_error"]).mean(axis=2)  # seeds x windows
        q = np.percentile(window, [25, 50, 75], axis=0)
        (line,) = ax.plot(c["window_end_minutes"], q[1], label=f"{label} (training)")
        ax.fill_between(c["window_end_minutes"], q[0], q[2], alpha=0.2, color=line.get_color())
        test = np.asarray(c["test_error"])
        if test.size:
            t = np.percentile(test.mean(axis=2), [25, 50, 75], axis=0)
            ax.errorbar(c["test_minutes"], t[1], yerr=[t[1] - t[0], t[2] - t[1]], fmt="s--",
                        color=line.get_color(), capsize=3, label=f"{label} (held-out)")
    ax.set_yscale("log")
    ax.set_xlabel("simulated learning time [min]")
    ax.set_ylabel("error [rad], mean over joints")
    ax.set_title(f"{table['spec']['preset']}: the {len(cells)} best settings")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3, which="both")
    fig.tight_layout()
    path = os.path.join(out_dir, "best_learning_curves.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def preset_curves(curves: Sequence[tuple], joints: Sequence[str], path: str) -> str:
    """Held-out error against simulated minutes, one panel per joint: for each (label, minutes, errors
    seeds x checkpoints x joints) of ``curves`` the median over the seeds with the quartile band, on a
    logarithmic error axis; a dotted line marks 20 minutes."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(joints), figsize=(11, 3.4), sharex=True)
    for label, minutes, errors in curves:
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
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
