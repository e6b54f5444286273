"""The sweep read-outs that docs/results.md quotes: goal_check, preset_table, plot_preset_curves and
error_floor, on cells written as the sweep store writes them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from acrl_lfd.cli import goal_check, plot_preset_curves, preset_table
from acrl_lfd.study import error_floor


def _cell(directory: Path, key: str, setting: dict, errors: np.ndarray, minutes: list) -> None:
    """A sweep cell as the sweep store writes it: cell.json and one seed_N.json per seed."""
    cell = directory / "cells" / key
    cell.mkdir(parents=True)
    (cell / "cell.json").write_text(json.dumps({"setting": setting}))
    steps = [round(m * 60 / 0.04) for m in minutes]
    for seed, run in enumerate(errors):
        (cell / f"seed_{seed}.json").write_text(
            json.dumps({"seed": seed, "result": {"test_error": run.tolist(), "test_steps": steps}}))


def test_goal_check_tells_a_resolved_difference_from_seed_noise(tmp_path, capsys):
    rng = np.random.default_rng(1)
    minutes = [0.0, 20.0, 45.0]
    base = 0.07 + 0.001 * rng.standard_normal((20, 3, 3))
    candidate = base.copy()
    candidate[:, :, 2] += 0.004  # the hand clearly worse; rotation and flexion the same draws
    _cell(tmp_path / "base", "a", {}, base, minutes)
    _cell(tmp_path / "cand", "b", {}, candidate, minutes)
    assert goal_check.main([str(tmp_path / "base"), str(tmp_path / "cand")]) == 0
    lines = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()[1:]}
    assert lines["hand"].count("above") == 2
    assert "above" not in lines["wrist_rotation"] and "below" not in lines["wrist_rotation"]


def test_goal_check_refuses_a_missing_checkpoint(tmp_path, capsys):
    _cell(tmp_path / "base", "a", {}, np.full((3, 2, 3), 0.07), [0.0, 45.0])
    _cell(tmp_path / "cand", "b", {}, np.full((3, 2, 3), 0.07), [0.0, 45.0])
    assert goal_check.main([str(tmp_path / "base"), str(tmp_path / "cand")]) == 2
    assert "no checkpoint at 20.0 min" in capsys.readouterr().err


@pytest.mark.ros  # draws with matplotlib, which the Python 3.8 core run does not install
def test_the_preset_table_and_curves_read_the_cells_a_setting_picks(tmp_path, capsys):
    minutes = [0.0, 20.0, 45.0]
    _cell(tmp_path / "sweep", "a", {"acrl.alpha_mu": 0.02}, np.full((4, 3, 3), 0.08), minutes)
    _cell(tmp_path / "sweep", "b", {"acrl.alpha_mu": 0.04}, np.full((2, 3, 3), 0.06), minutes)
    picked = f"fast={tmp_path / 'sweep'}=" + json.dumps({"acrl.alpha_mu": 0.04})
    assert preset_table.main([picked]) == 0
    (line,) = capsys.readouterr().out.splitlines()
    assert line.startswith('fast {"acrl.alpha_mu": 0.04} [2 seeds] | 20 min: 0.060 / 0.060 / 0.060 (0.060)')
    assert plot_preset_curves.main([str(tmp_path / "curves.png"), f"all={tmp_path / 'sweep'}"]) == 0
    assert (tmp_path / "curves.png").stat().st_size > 0


def test_the_error_floor_is_the_unexplained_part_of_the_targets():
    rng = np.random.default_rng(2)
    train_x, test_x = rng.random((4000, 3)), rng.random((500, 3))
    def truth(x):
        return np.stack([np.sin(3 * x[:, 0]), x[:, 1] * x[:, 2]], axis=1)

    exact = error_floor.neighbour_error(train_x, truth(train_x), test_x, truth(test_x), k=10)
    assert np.all(exact < 0.04)  # a function of the signals alone leaves only the neighbourhoods' spread
    noise = 0.1 * rng.standard_normal((500, 2))
    noisy = error_floor.neighbour_error(train_x, truth(train_x), test_x, truth(test_x) + noise, k=10)
    # what the signals do not show stays: about the noise's mean absolute value, 0.1 sqrt(2 / pi)
    assert np.all(np.abs(noisy - 0.1 * np.sqrt(2 / np.pi)) < 0.015)
