"""One offline-learning experiment: read the bags, train every seed, score, write the files and plots.

What ``train`` (and ``offline_experiment``) run: the training runs themselves are
:mod:`acrl_lfd.training.loop`'s (in parallel, :mod:`acrl_lfd.training.parallel`), the tables and files
:mod:`acrl_lfd.scoring.reporting`'s, the figures :mod:`acrl_lfd.scoring.plots`'.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any, Sequence

import numpy as np

from acrl_lfd.agent.features import EmgDifferential, Normalizer
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.demonstrations.dataset import Dataset, load_dataset
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.progress import ProgressBar
from acrl_lfd.scoring import plots
from acrl_lfd.scoring.reporting import representative_run, summarize, write_summary
from acrl_lfd.training.parallel import run_all
from acrl_lfd.training.problem import Problem, build_problem, reactive_baseline


def _log(quiet: bool, message: str) -> None:
    if not quiet:
        print(message, file=sys.stderr)


def _read(train_bags: Sequence[str], test_bags: Sequence[str], config: dict[str, Any],
          quiet: bool) -> tuple[Dataset, Dataset | None]:
    """The training data and the held-out data (None without held-out bags), their notes logged."""
    emg = EmgDifferential.from_config(config)
    _log(quiet, "reading {}".format(", ".join(train_bags)))
    train = load_dataset(train_bags, config, emg)
    test: Dataset | None = None
    if test_bags:
        _log(quiet, "reading held-out {}".format(", ".join(test_bags)))
        test = load_dataset(test_bags, config, emg)
    for note in train.notes + (test.notes if test is not None else []):
        _log(quiet, "  " + note)
    return train, test


def _trajectory_panels(problem: Problem, best: dict[str, Any], reactive: dict[str, np.ndarray],
                       with_test: bool) -> list[dict[str, Any]]:
    """The representative run's angles early and late in training (and on the held-out session), beside
    the targets and reactive control's."""
    traj = best["early_angles"].shape[0]
    n = problem.train_targets.shape[0]
    early_idx = np.arange(traj) % n
    late_idx = (best["late_start"] + np.arange(traj)) % n
    panels = [
        {
            "title": "early in training",
            "target": problem.train_targets[early_idx],
            "achieved": best["early_angles"],
            "reactive": reactive["train_angles"][early_idx],
        },
        {
            "title": "late in training (%.0f min)" % (problem.total_steps * problem.period / 60.0),
            "target": problem.train_targets[late_idx],
            "achieved": best["late_angles"],
            "reactive": reactive["train_angles"][late_idx],
        },
    ]
    if with_test and best["test_angles"] is not None:
        m = min(traj, problem.test_targets.shape[0])
        panels.append(
            {
                "title": "held-out test",
                "target": problem.test_targets[:m],
                "achieved": best["test_angles"][:m],
                "reactive": reactive["test_angles"][:m],
            }
        )
    return panels


def train_and_report(
    train_bags: Sequence[str],
    test_bag: str | Sequence[str] | None,
    out_dir: str,
    config: dict[str, Any],
    workers: int,
    quiet: bool = False,
) -> dict[str, Any]:
    """The whole offline-learning run: read, train every seed, score, write files; returns the summary.

    ``test_bag`` is one held-out bag or several read as one recording (the chunks of a split recording).
    """
    test_bags = [test_bag] if isinstance(test_bag, str) else list(test_bag or ())
    training = config["training"]
    train, test = _read(train_bags, test_bags, config, quiet)
    joints = list(config["learned_joints"])
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *joints])
    normalizer = Normalizer.from_config(config, limits)
    preset_name = str(training["preset"])
    preset = load_preset(preset_name)
    metadata = {
        "training_bags": [os.path.basename(p) for p in train_bags],
        "test_bag": ", ".join(os.path.basename(p) for p in test_bags) or None,
    }
    problem = build_problem(config, preset_name, preset, train, test, normalizer, limits, metadata)
    runs = int(training["runs"])
    seeds = [int(training["seed"]) + r for r in range(runs)]
    os.makedirs(out_dir, exist_ok=True)
    policy_paths = [os.path.join(out_dir, f"policy_run{r:02d}.npz") for r in range(runs)]
    _log(
        quiet,
        f"training {runs} run(s) of {preset_name} for {problem.total_steps * problem.period / 60.0:.1f} "
        f"simulated minutes on {train.duration:.1f} s of demonstration, {workers} worker(s)",
    )
    bar = ProgressBar(problem.total_steps * runs, label="train", enabled=not quiet)
    started = time.time()
    results = run_all(problem, seeds, policy_paths, workers, progress=bar.update)
    bar.close()
    wall = time.time() - started
    reactive = reactive_baseline(problem)
    guard = config["plant"].get("limit_guard", {})
    summary = summarize(
        joints, problem.period, problem.window_steps, results, reactive, guard.get("long_at_limit", 0.1)
    )
    summary["limit_guard"] = dict(guard)
    summary["preset"] = preset_name
    summary["wall_seconds_total"] = wall
    summary["workers"] = workers
    summary["training_bags"] = list(train_bags)
    summary["test_bag"] = ", ".join(test_bags) or None
    summary["demonstration_seconds"] = train.duration
    summary["notes"] = train.notes + (test.notes if test is not None else [])
    summary["policies"] = policy_paths
    summary["files"] = write_summary(summary, out_dir)

    pick = representative_run(results)
    panels = _trajectory_panels(problem, results[pick], reactive, test is not None)
    summary["plots"] = [
        plots.learning_curves(
            summary,
            os.path.join(out_dir, "learning.png"),
            title=f"{preset_name}: mean absolute angular error over learning",
        ),
        plots.trajectories(
            joints,
            problem.period,
            panels,
            os.path.join(out_dir, "trajectories.png"),
            title=f"{preset_name}, run {pick}: target, ACRL and reactive",
        ),
    ]
    summary["representative_run"] = pick
    write_summary(summary, out_dir)
    return summary
