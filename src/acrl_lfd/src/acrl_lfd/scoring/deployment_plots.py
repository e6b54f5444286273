"""The deployed trajectories as a PNG: per learned joint the intended angle, what the arm did under the
policy, what the policy does on the learner's plant, and reactive control; the user's elbow on top."""

from __future__ import annotations

from typing import Any

import numpy as np

from acrl_lfd.figures import pyplot, save_figure
from acrl_lfd.scoring.deployment import TrialScore


def trial_trajectories(score: TrialScore, period: float, path: str, title: str = "") -> str:
    plt = pyplot()
    rows = 1 + len(score.joints)
    fig, axes = plt.subplots(rows, 1, figsize=(10.0, 1.9 * rows + 1.0), sharex=True, squeeze=False)
    angles = score.angles
    t = np.arange(angles["target"].shape[0]) * period
    elbow: Any = axes[0, 0]
    elbow.plot(t, angles["elbow"], color="tab:purple", linewidth=1.0)
    elbow.set_ylabel("elbow_flexion\n[rad]")
    elbow.set_title("the user's elbow (EMG proportional control)", fontsize=8, loc="left")
    elbow.grid(True, alpha=0.3)
    for j, joint in enumerate(score.joints):
        ax = axes[1 + j, 0]
        ax.plot(t, angles["target"][:, j], color="black", linewidth=1.6, label="intended")
        ax.plot(t, angles["deployed"][:, j], color="tab:blue", linewidth=1.1, label="deployed on the arm")
        ax.plot(t, angles["predicted"][:, j], color="tab:green", linestyle=":", linewidth=1.1,
                label="the policy on the learner's plant")
        ax.plot(t, angles["reactive"][:, j], color="tab:orange", linestyle="--", linewidth=1.0,
                label="reactive")
        errors = (f"mean |error|: deployed {score.deployed[j]:.3f} rad, on the plant "
                  f"{score.predicted[j]:.3f} rad, reactive {score.reactive[j]:.3f} rad")
        ax.set_title(errors, fontsize=8, loc="left")
        ax.set_ylabel(f"{joint}\n[rad]")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time since the trial's recording began [s]")
    # one legend between the title and the panels, where it hides no data
    handles, labels = axes[1, 0].get_legend_handles_labels()
    top = 1.0 - 0.75 / fig.get_figheight()
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, top), ncol=4, fontsize=8)
    fig.suptitle(title or "Deployment: intended, deployed, predicted and reactive trajectories")
    fig.tight_layout(rect=(0, 0, 1, top))
    return save_figure(fig, plt, path)
