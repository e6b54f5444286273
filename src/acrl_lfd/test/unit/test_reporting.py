"""Quartiles over runs, the summary table and files, and the progress bar."""

from __future__ import annotations

import csv
import io
import json

import numpy as np

from acrl_lfd.progress import ProgressBar
from acrl_lfd.scoring.reporting import quartiles, representative_run, summarize, table, write_summary


def _result(window_error, test_error, wall=2.0):
    return {
        "window_error": np.asarray(window_error, dtype=float),
        "test_error": np.asarray(test_error, dtype=float),
        "test_steps": np.array([0, 3000]),
        "steps": 6000,
        "wall_seconds": wall,
        "test_wall_seconds": 0.5,
    }


def test_quartiles_are_taken_across_runs():
    q = quartiles(np.array([[1.0, 10.0], [2.0, 20.0], [3.0, 30.0], [4.0, 40.0], [5.0, 50.0]]))
    np.testing.assert_allclose(q["median"], [3.0, 30.0])
    np.testing.assert_allclose(q["q25"], [2.0, 20.0])
    np.testing.assert_allclose(q["q75"], [4.0, 40.0])


def test_summary_files_and_table(tmp_path):
    joints = ["wrist_rotation", "hand"]
    results = [
        _result([[0.5, 0.4], [0.2, 0.1]], [[0.6, 0.5], [0.2, 0.1]]),
        _result([[0.7, 0.6], [0.3, 0.2]], [[0.8, 0.7], [0.4, 0.3]]),
        _result([[0.6, 0.5], [0.25, 0.15]], [[0.7, 0.6], [0.3, 0.2]]),
    ]
    reactive = {
        "train_window_error": np.array([[0.1, 0.05], [0.1, 0.05]]),
        "test_error": np.array([[0.1, 0.05], [0.1, 0.05]]),
    }
    summary = summarize(joints, 0.04, 3000, results, reactive)
    assert summary["window_end_minutes"] == [2.0, 4.0]
    assert summary["train"]["hand"]["median"] == [0.5, 0.15]
    final = summary["test"]["wrist_rotation"]
    assert final["final"]["median"] == 0.3 and final["untrained_median"] == 0.7
    assert abs(final["ratio_to_reactive"] - 3.0) < 1e-12
    assert summary["throughput"]["simulated_minutes_per_wall_second_per_run"] == 4.0 / 1.5
    assert representative_run(results) == 2
    text = table(summary)
    assert "wrist_rotation" in text and "3.00" in text
    json_path, csv_path = write_summary(summary, str(tmp_path))
    with open(json_path) as stream:
        assert json.load(stream)["test"]["hand"]["reactive"] == 0.05
    with open(csv_path) as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 2 * 2 + 2 * 2  # train windows and test checkpoints, per joint
    assert rows[0] == {
        "phase": "train",
        "minutes": "2.000",
        "joint": "wrist_rotation",
        "q25": "0.550000",
        "median": "0.600000",
        "q75": "0.650000",
        "reactive": "0.100000",
    }


def test_progress_bar_prints_deciles_when_not_on_a_terminal():
    stream = io.StringIO()
    bar = ProgressBar(100, label="train", stream=stream)
    for _ in range(100):
        bar.update(1)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert [line.split()[1] for line in lines] == [f"{p}%" for p in range(0, 101, 10)]
    quiet = io.StringIO()
    ProgressBar(10, stream=quiet, enabled=False).update(10)
    assert quiet.getvalue() == ""
