"""The thesis's evaluation: mean absolute angular error per joint, quartiles over runs, beside reactive.

Training error is averaged over windows of simulated time (2 minutes by default); held-out test error
is the error of the frozen policy over the whole test data, at checkpoints during training and at the
end. The summary is written as JSON (everything) and CSV (one row per phase, time and joint).
"""

from __future__ import annotations

import csv
import json
import os
from typing import Any, Mapping, Sequence

import numpy as np


def quartiles(values: np.ndarray, axis: int = 0) -> dict[str, np.ndarray]:
    """25th, 50th and 75th percentiles across ``axis`` (the runs)."""
    q = np.percentile(np.asarray(values, dtype=np.float64), [25, 50, 75], axis=axis)
    return {"q25": q[0], "median": q[1], "q75": q[2]}


def _list(array: Any) -> Any:
    return np.asarray(array).tolist()


def summarize(
    joints: Sequence[str],
    period: float,
    window_steps: int,
    results: Sequence[Mapping[str, Any]],
    reactive: Mapping[str, np.ndarray],
) -> dict[str, Any]:
    """Quartiles over runs of every error measure, with the reactive baseline beside each."""
    window_error = np.stack([r["window_error"] for r in results])  # runs x windows x J
    total = int(results[0]["steps"])
    n_windows = window_error.shape[1]
    ends = np.minimum((np.arange(n_windows) + 1) * window_steps, total)
    summary: dict[str, Any] = {
        "joints": list(joints),
        "runs": len(results),
        "simulated_minutes": total * period / 60.0,
        "window_end_minutes": _list(ends * period / 60.0),
        "train": {},
        "test": {},
    }
    q = quartiles(window_error)
    for j, joint in enumerate(joints):
        summary["train"][joint] = {
            "q25": _list(q["q25"][:, j]),
            "median": _list(q["median"][:, j]),
            "q75": _list(q["q75"][:, j]),
            "reactive": _list(reactive["train_window_error"][:, j]),
        }
    if results[0]["test_error"].shape[0]:
        test_error = np.stack([r["test_error"] for r in results])  # runs x checkpoints x J
        steps = results[0]["test_steps"]
        summary["test_checkpoint_minutes"] = _list(steps * period / 60.0)
        q = quartiles(test_error)
        reactive_test = reactive["test_error"].mean(axis=0)
        for j, joint in enumerate(joints):
            final = quartiles(test_error[:, -1, j])
            summary["test"][joint] = {
                "q25": _list(q["q25"][:, j]),
                "median": _list(q["median"][:, j]),
                "q75": _list(q["q75"][:, j]),
                "final": {k: float(v) for k, v in final.items()},
                "untrained_median": float(np.median(test_error[:, 0, j])),
                "reactive": float(reactive_test[j]),
                "ratio_to_reactive": float(final["median"] / reactive_test[j])
                if reactive_test[j] > 0
                else None,
            }
    train_wall = np.array([r["wall_seconds"] - r.get("test_wall_seconds", 0.0) for r in results])
    minutes = total * period / 60.0
    summary["throughput"] = {
        "simulated_minutes_per_wall_second_per_run": float(np.median(minutes / train_wall)),
        "training_wall_seconds_per_run_median": float(np.median(train_wall)),
        "wall_seconds_per_run_median_with_tests": float(np.median([r["wall_seconds"] for r in results])),
        "microseconds_per_3_joint_step": float(np.median(train_wall / total * 1e6)),
    }
    return summary


def representative_run(results: Sequence[Mapping[str, Any]]) -> int:
    """Index of the run whose final test error (mean over joints) is the median; the last run if no test."""
    if not results[0]["test_error"].shape[0]:
        return len(results) - 1
    scores = np.array([r["test_error"][-1].mean() for r in results])
    return int(np.argsort(scores)[len(scores) // 2])


def write_summary(summary: Mapping[str, Any], directory: str, stem: str = "metrics") -> list[str]:
    """``<stem>.json`` (the whole summary) and ``<stem>.csv`` (one row per phase, time, joint)."""
    os.makedirs(directory, exist_ok=True)
    json_path = os.path.join(directory, stem + ".json")
    with open(json_path, "w") as stream:
        json.dump(summary, stream, indent=2, sort_keys=True)
        stream.write("\n")
    csv_path = os.path.join(directory, stem + ".csv")
    with open(csv_path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["phase", "minutes", "joint", "q25", "median", "q75", "reactive"])
        for joint, row in summary.get("train", {}).items():
            for m, minutes in enumerate(summary["window_end_minutes"]):
                writer.writerow(
                    [
                        "train",
                        f"{minutes:.3f}",
                        joint,
                        "{:.6f}".format(row["q25"][m]),
                        "{:.6f}".format(row["median"][m]),
                        "{:.6f}".format(row["q75"][m]),
                        "{:.6f}".format(row["reactive"][m]),
                    ]
                )
        for joint, row in summary.get("test", {}).items():
            for m, minutes in enumerate(summary.get("test_checkpoint_minutes", [])):
                writer.writerow(
                    [
                        "test",
                        f"{minutes:.3f}",
                        joint,
                        "{:.6f}".format(row["q25"][m]),
                        "{:.6f}".format(row["median"][m]),
                        "{:.6f}".format(row["q75"][m]),
                        "{:.6f}".format(row["reactive"]),
                    ]
                )
    return [json_path, csv_path]


def table(summary: Mapping[str, Any]) -> str:
    """The per-joint comparison: ACRL test error (median over runs), reactive error and their ratio."""
    lines = [f"{'joint':<16} {'ACRL test [rad]':>14} {'reactive [rad]':>14} {'ratio':>8}"]
    for joint, row in summary.get("test", {}).items():
        ratio = row["ratio_to_reactive"]
        lines.append(
            f"{joint:<16} {row['final']['median']:14.4f} {row['reactive']:14.4f} "
            f"{'-' if ratio is None else format(ratio, '.2f'):>8}"
        )
    return "\n".join(lines)
