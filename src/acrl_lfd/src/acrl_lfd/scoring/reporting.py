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


def _ratio(acrl: float, reactive: float) -> float | None:
    """ACRL error over reactive error (None when reactive control is exact)."""
    return float(acrl / reactive) if reactive > 0 else None


def summarize(
    joints: Sequence[str],
    period: float,
    window_steps: int,
    results: Sequence[Mapping[str, Any]],
    reactive: Mapping[str, np.ndarray],
    long_at_limit: float = 0.1,
) -> dict[str, Any]:
    """Quartiles over runs of every error measure, with the reactive baseline beside each.

    ``time_at_limit`` says how long each joint sat at a limit; a run whose joint spent more than
    ``long_at_limit`` of its last training window or of the final test session there is listed by name.
    """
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
                "ratio_to_reactive": _ratio(final["median"], reactive_test[j]),
            }
    if "window_at_limit" in results[0]:
        summary["time_at_limit"] = time_at_limit(joints, window_at_limit_of(results), results, long_at_limit)
    train_wall = np.array([r["wall_seconds"] - r.get("test_wall_seconds", 0.0) for r in results])
    minutes = total * period / 60.0
    summary["throughput"] = {
        "simulated_minutes_per_wall_second_per_run": float(np.median(minutes / train_wall)),
        "training_wall_seconds_per_run_median": float(np.median(train_wall)),
        "wall_seconds_per_run_median_with_tests": float(np.median([r["wall_seconds"] for r in results])),
        "microseconds_per_3_joint_step": float(np.median(train_wall / total * 1e6)),
    }
    return summary


def window_at_limit_of(results: Sequence[Mapping[str, Any]]) -> np.ndarray:
    """runs x windows x J: the fraction of each training window every joint spent at a limit."""
    return np.stack([r["window_at_limit"] for r in results])


def time_at_limit(
    joints: Sequence[str],
    windows: np.ndarray,
    results: Sequence[Mapping[str, Any]],
    long_at_limit: float,
) -> dict[str, Any]:
    """Per joint, fractions of time at a limit (training, last window, final test) over runs, and the runs
    whose joint sat at a limit for long."""
    last = windows[:, -1, :]
    whole = windows.mean(axis=1)
    tests = [r["test_at_limit"][-1] if len(r["test_at_limit"]) else None for r in results]
    guard = np.stack([np.asarray(r.get("guard_seconds", np.zeros(len(joints)))) for r in results])
    out: dict[str, Any] = {"long_at_limit": float(long_at_limit), "joints": {}, "long_runs": []}
    for j, joint in enumerate(joints):
        entry = {
            "training_median": float(np.median(whole[:, j])),
            "training_max": float(whole[:, j].max()),
            "last_window_median": float(np.median(last[:, j])),
            "last_window_max": float(last[:, j].max()),
            "per_run_training": _list(whole[:, j]),
            "per_run_last_window": _list(last[:, j]),
            "guard_seconds_per_run": _list(guard[:, j]),
        }
        if tests[0] is not None:
            test = np.array([t[j] for t in tests])
            entry.update(
                test_median=float(np.median(test)), test_max=float(test.max()), per_run_test=_list(test)
            )
        out["joints"][joint] = entry
    for r, result in enumerate(results):
        for j, joint in enumerate(joints):
            test = tests[r][j] if tests[r] is not None else 0.0
            if last[r, j] > long_at_limit or test > long_at_limit:
                out["long_runs"].append({
                    "run": int(result["run"]), "seed": int(result["seed"]), "joint": joint,
                    "last_window": float(last[r, j]), "test": float(test),
                })
    return out


def representative_run(results: Sequence[Mapping[str, Any]]) -> int:
    """Index of the run whose final test error (mean over joints) is the median; the last run if no test."""
    if not results[0]["test_error"].shape[0]:
        return len(results) - 1
    scores = np.array([r["test_error"][-1].mean() for r in results])
    return int(np.argsort(scores)[len(scores) // 2])


def _csv_row(phase: str, minutes: float, joint: str, row: Mapping[str, Any], m: int, reactive: float) -> list:
    """One metrics.csv row: the quartiles over runs at entry ``m`` of a joint's series, and reactive."""
    values = [row["q25"][m], row["median"][m], row["q75"][m], reactive]
    return [phase, f"{minutes:.3f}", joint, *(f"{v:.6f}" for v in values)]


def write_json(summary: Mapping[str, Any], path: str) -> str:
    """The whole summary as indented, key-sorted JSON."""
    with open(path, "w") as stream:
        json.dump(summary, stream, indent=2, sort_keys=True)
        stream.write("\n")
    return path


def write_summary(summary: Mapping[str, Any], directory: str, stem: str = "metrics") -> list[str]:
    """``<stem>.json`` (the whole summary) and ``<stem>.csv`` (one row per phase, time, joint)."""
    os.makedirs(directory, exist_ok=True)
    json_path = write_json(summary, os.path.join(directory, stem + ".json"))
    csv_path = os.path.join(directory, stem + ".csv")
    with open(csv_path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["phase", "minutes", "joint", "q25", "median", "q75", "reactive"])
        for joint, row in summary.get("train", {}).items():
            for m, minutes in enumerate(summary["window_end_minutes"]):
                writer.writerow(_csv_row("train", minutes, joint, row, m, row["reactive"][m]))
        for joint, row in summary.get("test", {}).items():
            for m, minutes in enumerate(summary.get("test_checkpoint_minutes", [])):
                writer.writerow(_csv_row("test", minutes, joint, row, m, row["reactive"]))
    return [json_path, csv_path]


def transfer_errors(
    joints: Sequence[str], errors: np.ndarray, reactive: np.ndarray, reference: np.ndarray | None
) -> dict[str, Any]:
    """Per joint: quartiles over policies of their error on a new session (``errors``: policies x J),
    reactive control's error there, the ratio, and the policies' median training-day test error."""
    q = quartiles(errors)
    return {
        joint: {
            "q25": float(q["q25"][j]),
            "median": float(q["median"][j]),
            "q75": float(q["q75"][j]),
            "per_policy": errors[:, j].tolist(),
            "reactive": float(reactive[j]),
            "ratio_to_reactive": _ratio(q["median"][j], reactive[j]),
            "training_day_test_median": None if reference is None else float(np.median(reference[:, j])),
        }
        for j, joint in enumerate(joints)
    }


def write_transfer(summary: Mapping[str, Any], directory: str) -> list[str]:
    """``evaluation.json`` (the whole summary) and ``evaluation.csv`` (one row per joint)."""
    os.makedirs(directory, exist_ok=True)
    json_path = os.path.join(directory, "evaluation.json")
    csv_path = os.path.join(directory, "evaluation.csv")
    with open(csv_path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["joint", "q25", "median", "q75", "reactive", "ratio_to_reactive"])
        for joint, row in summary["joints"].items():
            ratio = row["ratio_to_reactive"]
            values = [row["q25"], row["median"], row["q75"], row["reactive"]]
            writer.writerow([joint, *(f"{v:.6f}" for v in values), "" if ratio is None else f"{ratio:.4f}"])
    write_json(dict(summary, files=[json_path, csv_path]), json_path)
    return [json_path, csv_path]


def print_outputs(summary: Mapping[str, Any]) -> None:
    """The written files and plots, one path a line (what the command line tools end with)."""
    for path in summary["files"] + summary["plots"]:
        print(path)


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


def transfer_table(summary: Mapping[str, Any]) -> str:
    """Per joint: the policies' median error on the new session, reactive, ratio, and the training day."""
    lines = [f"{'joint':<16} {'ACRL [rad]':>11} {'reactive [rad]':>14} {'ratio':>7} {'training day':>13}"]
    for joint, row in summary["joints"].items():
        ratio = row["ratio_to_reactive"]
        ref = row["training_day_test_median"]
        lines.append(
            f"{joint:<16} {row['median']:11.4f} {row['reactive']:14.4f} "
            f"{'-' if ratio is None else format(ratio, '.2f'):>7} "
            f"{'-' if ref is None else format(ref, '.4f'):>13}"
        )
    return "\n".join(lines)
