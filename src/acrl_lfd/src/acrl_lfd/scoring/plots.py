"""PNG figures in the style of the thesis's Figs. 3.6-3.8 (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.figures import pyplot, save_figure


def learning_curves(summary: Mapping[str, Any], path: str, title: str = "") -> str:
    """Fig. 3.6: training error per window (median and quartiles over runs), held-out test error at
    checkpoints, and reactive control on both, one panel per joint."""
    plt = pyplot()
    from matplotlib import ticker

    joints = summary["joints"]
    fig, axes = plt.subplots(
        len(joints), 1, figsize=(7.5, 2.4 * len(joints) + 0.6), sharex=True, squeeze=False
    )
    minutes = np.asarray(summary["window_end_minutes"])
    for ax, joint in zip(axes[:, 0], joints):
        train = summary["train"][joint]
        ax.fill_between(minutes, train["q25"], train["q75"], color="tab:blue", alpha=0.25, linewidth=0)
        ax.plot(minutes, train["median"], color="tab:blue", marker="o", markersize=3, label="ACRL, training")
        ax.plot(minutes, train["reactive"], color="tab:gray", linestyle="--", label="reactive, training")
        test = summary.get("test", {}).get(joint)
        if test is not None:
            at = np.asarray(summary["test_checkpoint_minutes"])
            med = np.asarray(test["median"])
            err = np.vstack([med - np.asarray(test["q25"]), np.asarray(test["q75"]) - med])
            ax.errorbar(
                at,
                med,
                yerr=err,
                color="tab:red",
                marker="s",
                markersize=4,
                capsize=3,
                linestyle=":",
                label="ACRL, held-out test",
            )
            ax.axhline(test["reactive"], color="tab:red", linestyle="--", alpha=0.6, label="reactive, test")
        ax.set_ylabel(f"{joint}\nmean |error| [rad]")
        # logarithmic, so that the untrained error and the gap to reactive control are both readable
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(ticker.LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
        ax.yaxis.set_minor_formatter(ticker.NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8, ncol=2)
    axes[-1, 0].set_xlabel("simulated learning time [min]")
    runs = f"median and quartiles over {summary['runs']} runs"
    fig.suptitle(f"{title} ({runs})" if title else f"Mean absolute angular error ({runs})")
    fig.tight_layout()
    return save_figure(fig, plt, path)


def trajectories(
    joints: Sequence[str],
    period: float,
    panels: Sequence[Mapping[str, Any]],
    path: str,
    title: str = "",
) -> str:
    """Fig. 3.7: target, ACRL-achieved and reactive trajectories, one column per excerpt (e.g. early and
    late in training, and held-out test), one row per joint.

    Each panel is ``{"title", "target" (n, J), "achieved" (n, J), "reactive" (n, J)}``.
    """
    plt = pyplot()
    fig, axes = plt.subplots(
        len(joints),
        len(panels),
        figsize=(4.0 * len(panels), 2.2 * len(joints) + 0.6),
        sharey="row",
        squeeze=False,
    )
    for c, panel in enumerate(panels):
        n = np.asarray(panel["target"]).shape[0]
        t = np.arange(n) * period
        for r, _joint in enumerate(joints):
            ax = axes[r, c]
            # reactive control lies almost on the target: dashed and in colour on top of it, so it shows
            ax.plot(t, np.asarray(panel["target"])[:, r], color="black", linewidth=1.6, label="target")
            ax.plot(t, np.asarray(panel["achieved"])[:, r], color="tab:blue", linewidth=1.0, label="ACRL")
            ax.plot(
                t,
                np.asarray(panel["reactive"])[:, r],
                color="tab:orange",
                linestyle="--",
                linewidth=1.0,
                label="reactive",
            )
            ax.grid(True, alpha=0.3)
            if r == 0:
                ax.set_title(panel["title"], fontsize=10)
            if c == 0:
                ax.set_ylabel(f"{joints[r]} [rad]")
            if r == len(joints) - 1:
                ax.set_xlabel("time [s]")
    # one legend for the figure, between the title and the panels, where it hides no data
    handles, labels = axes[0, 0].get_legend_handles_labels()
    top = 1.0 - 0.7 / fig.get_figheight()  # room for two text lines [inch], whatever the figure's height
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, top), ncol=3, fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, top))
    return save_figure(fig, plt, path)


def transfer(
    joints: Sequence[str],
    acrl: np.ndarray,
    reactive: np.ndarray,
    path: str,
    reference: np.ndarray | None = None,
    title: str = "",
) -> str:
    """Fig. 3.8: error of stored policies on another session's data (quartiles over policies), beside
    reactive control and, if given, the error on the original test data."""
    plt = pyplot()
    acrl = np.atleast_2d(np.asarray(acrl))
    x = np.arange(len(joints))
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    width = 0.27
    _quartile_bars(ax, x - width, acrl, width, "tab:blue", "ACRL, new session")
    if reference is not None:
        _quartile_bars(
            ax, x, np.atleast_2d(np.asarray(reference)), width, "tab:cyan", "ACRL, training-day test"
        )
    ax.bar(x + width, reactive, width, color="tab:gray", label="reactive, new session")
    ax.set_xticks(x)
    ax.set_xticklabels(joints)
    ax.set_ylabel("mean |error| [rad]")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(
        title or f"Transfer to another session (median and quartiles over {acrl.shape[0]} policies)",
        fontsize=11,
    )
    fig.tight_layout()
    return save_figure(fig, plt, path)


def _quartile_bars(ax: Any, x: np.ndarray, values: np.ndarray, width: float, color: str, label: str) -> None:
    """Bars at the medians over rows (policies) of ``values``, with the quartiles as error bars."""
    q = np.percentile(values, [25, 50, 75], axis=0)
    ax.bar(x, q[1], width, yerr=[q[1] - q[0], q[2] - q[1]], capsize=3, color=color, label=label)
