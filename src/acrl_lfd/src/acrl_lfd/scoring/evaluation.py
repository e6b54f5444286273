"""Scoring stored policies on another demonstration session (the thesis's Fig. 3.8 transfer).

The bags are read and normalized exactly as in training (the configuration and EMG smoothing stored in
the policy), the frozen policies drive the simulated joints through them, and their error is compared
with reactive control on the same data.
"""

from __future__ import annotations

import os
import sys
from typing import Any

import numpy as np

from acrl_lfd.agent.features import EmgDifferential, Normalizer
from acrl_lfd.agent.policy import Policy, PolicyError
from acrl_lfd.config import merge
from acrl_lfd.demonstrations.dataset import load_dataset
from acrl_lfd.scoring import plots
from acrl_lfd.scoring.reporting import transfer_errors, write_transfer
from acrl_lfd.training.loop import play_policy
from acrl_lfd.training.problem import build_problem, reactive_baseline


def evaluate(
    policy_paths: list[str], bags: list[str], out_dir: str, action: str = "mean", quiet: bool = False
) -> dict[str, Any]:
    """Error of each policy on ``bags`` beside reactive control; writes the files, returns the summary."""
    policies = [Policy.load(path, seed=k) for k, path in enumerate(policy_paths)]
    first = policies[0].metadata
    for path, policy in zip(policy_paths, policies):
        if policy.joints != policies[0].joints or policy.metadata["normalization"] != first["normalization"]:
            raise PolicyError(
                path, f"trained for other joints or another normalization than {policy_paths[0]}"
            )
        if policy.metadata["emg"] != first["emg"]:
            raise PolicyError(path, f"trained on other EMG sensors or smoothing than {policy_paths[0]}")
    config = merge(first["config"], {"training": {"test_action": action}})
    data = load_dataset(bags, config, EmgDifferential.from_settings(first["emg"]))
    if not quiet:
        for note in data.notes:
            print("  " + note, file=sys.stderr)
    joints = policies[0].joints
    normalizer = Normalizer(first["normalization"])
    limits = {j: tuple(first["joint_limits"][j]) for j in joints}
    problem = build_problem(config, first["preset"], {}, data, data, normalizer, limits)
    errors, angles = [], []
    for k, policy in enumerate(policies):
        learners = policy.learners
        achieved = play_policy(
            problem, policy.coder, learners, problem.test_signals, problem.test_targets, action, seed=k
        )
        angles.append(achieved)
        errors.append(np.abs(problem.test_targets - achieved).mean(axis=0))
    errors_arr = np.array(errors)
    reactive = reactive_baseline(problem)
    reactive_error = reactive["test_error"].mean(axis=0)
    reference = [p.metadata.get("final_test_error") for p in policies]
    reference_arr = np.array(reference) if all(r is not None for r in reference) else None
    summary: dict[str, Any] = {
        "policies": list(policy_paths),
        "bags": list(bags),
        "action": action,
        "seconds": data.duration,
        "notes": data.notes,
        "joints": transfer_errors(joints, errors_arr, reactive_error, reference_arr),
    }
    os.makedirs(out_dir, exist_ok=True)
    pick = int(np.argsort(errors_arr.mean(axis=1))[len(policies) // 2])
    steps = min(problem.trajectory_steps, len(data))
    summary["plots"] = [
        plots.transfer(
            joints, errors_arr, reactive_error, os.path.join(out_dir, "transfer.png"), reference=reference_arr
        ),
        plots.trajectories(
            joints,
            problem.period,
            [
                {
                    "title": "new session: " + ", ".join(os.path.basename(b) for b in bags),
                    "target": problem.test_targets[:steps],
                    "achieved": angles[pick][:steps],
                    "reactive": reactive["test_angles"][:steps],
                }
            ],
            os.path.join(out_dir, "transfer_trajectories.png"),
            title=f"{os.path.basename(policy_paths[pick])}: target, ACRL and reactive",
        ),
    ]
    summary["files"] = write_transfer(summary, out_dir)
    return summary
