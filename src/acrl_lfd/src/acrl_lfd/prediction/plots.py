"""PNG figures in the style of the thesis's Figs. 5.3-5.5: predictions against the true return over time."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from acrl_lfd.figures import pyplot, save_figure
from acrl_lfd.prediction.returns import Evaluation


def prediction_figure(
    path: str,
    name: str,
    time: np.ndarray,
    cumulant: np.ndarray,
    truth: np.ndarray,
    predictions: Sequence[tuple],
    objects: np.ndarray | None = None,
    excerpt: float = 30.0,
) -> str:
    """One GVF: the target angle, the true normalized return and each prediction, early and late.

    ``predictions``: (label, values) pairs, e.g. with and without vision; ``objects``: the object signal
    per update, shaded behind the curves.
    """
    plt = pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharey=True)
    t = np.asarray(time)
    spans = [(t[0], t[0] + excerpt), (max(t[0], t[-1] - excerpt), t[-1])]
    colours = ["tab:red", "tab:purple", "tab:green", "tab:brown"]
    for ax, (lo, hi), title in zip(axes, spans, ("first", "last")):
        inside = (t >= lo) & (t <= hi)
        tm = t[inside] / 60.0
        if objects is not None:
            ax2 = ax.twinx()
            ax2.fill_between(tm, 0, np.asarray(objects)[inside], step="post", color="0.85", zorder=0)
            ax2.set_ylim(0, 3.5)
            ax2.set_yticks([0, 1, 2, 3])
            ax2.set_ylabel("object", color="0.5")
            ax.set_zorder(ax2.get_zorder() + 1)
            ax.patch.set_visible(False)
        ax.plot(tm, np.asarray(cumulant)[inside], color="0.4", lw=1.0, label="target angle (cumulant)")
        ax.plot(tm, np.asarray(truth)[inside], color="k", lw=1.6, label="true return x (1 - gamma)")
        for (label, values), colour in zip(predictions, colours):
            ax.plot(tm, np.asarray(values)[inside], color=colour, lw=1.2, label=label)
        ax.set_title(f"{name}: the {title} {excerpt:.0f} s")
        ax.set_xlabel("time [min]")
        ax.set_ylabel("angle [rad]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return save_figure(fig, plt, path)


def nrmse_figure(path: str, evaluation: Evaluation, pairs: Sequence[tuple]) -> str:
    """NRMSE per window for each GVF; ``pairs`` are (name with vision, name without or None)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(pairs), figsize=(4 * len(pairs), 3.4), sharey=True, squeeze=False)
    minutes = evaluation.window_end / 60.0
    for ax, (with_name, without_name) in zip(axes[0], pairs):
        k = evaluation.names.index(with_name)
        ax.plot(minutes, evaluation.nrmse[:, k], "o-", color="tab:red", label="with vision")
        if without_name is not None:
            j = evaluation.names.index(without_name)
            ax.plot(minutes, evaluation.nrmse[:, j], "s--", color="tab:purple", label="without vision")
        ax.axhline(evaluation.bound, color="0.5", lw=0.8, ls=":", label=f"accurate (< {evaluation.bound:g})")
        ax.set_title(with_name)
        ax.set_xlabel("time [min]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(f"NRMSE per {evaluation.window:.0f} s window")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, plt, path)
