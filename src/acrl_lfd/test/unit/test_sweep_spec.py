"""Sweep specs: expansion into settings, and a clear error for every kind of mistake."""

from __future__ import annotations

from pathlib import Path

import pytest

from acrl_lfd.cli.sweep import main
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.study.spec import batches, check_spec, read_spec, resolved_preset, settings
from bento_common.validation import ConfigError

BASE = {"preset": "study1", "train": ["a.bag"], "parameters": {"acrl.alpha_mu": [0.01, 0.02]}}


def _problems(**changes) -> str:
    data = {**BASE, **changes}
    with pytest.raises(ConfigError) as caught:
        check_spec(data, "spec.yaml")
    return str(caught.value)


def test_a_grid_is_the_product_of_the_values_in_order():
    spec = check_spec({**BASE, "parameters": {"acrl.alpha_mu": [0.01, 0.02], "acrl.lambda": [0.5, 0.7, 0.9]},
                       "seeds": 3, "first_seed": 5, "train": ["a.bag", ["b.bag", "c.bag"]]})
    cells = settings(spec)
    assert len(cells) == 6
    assert cells[0] == {"acrl.alpha_mu": 0.01, "acrl.lambda": 0.5}
    assert cells[-1] == {"acrl.alpha_mu": 0.02, "acrl.lambda": 0.9}
    assert spec.seeds == [5, 6, 7] and spec.train == [["a.bag"], ["b.bag", "c.bag"]]
    preset = resolved_preset("study1", cells[-1])
    assert preset["acrl"]["alpha_mu"] == 0.02 and preset["acrl"]["lambda"] == 0.9
    assert preset["acrl"]["alpha_v"] == 0.1  # the rest is the base preset's


def test_a_random_search_draws_reproducibly_inside_the_ranges():
    data = {**BASE, "search": "random", "samples": 20, "sampler_seed": 3,
            "parameters": {"acrl.alpha_mu": {"log_uniform": [0.001, 0.1]},
                           "acrl.lambda": {"uniform": [0.5, 0.9]},
                           "tiles.memory_size": {"choice": [1024, 4096]}, "acrl.sigma_c": [0.5, 1.0]}}
    first, again = settings(check_spec(data)), settings(check_spec(data))
    assert first == again and len(first) == 20
    assert all(0.001 <= s["acrl.alpha_mu"] <= 0.1 and 0.5 <= s["acrl.lambda"] <= 0.9 for s in first)
    assert {s["tiles.memory_size"] for s in first} == {1024, 4096}
    assert {s["acrl.sigma_c"] for s in first} <= {0.5, 1.0}
    assert settings(check_spec({**data, "sampler_seed": 4})) != first


def test_tilings_can_be_swept():
    levels = [[{"tilings": 10, "resolution": 4}],
              [{"tilings": 25, "resolution": 4}, {"tilings": 25, "resolution": 8}]]
    spec = check_spec({**BASE, "parameters": {"tiles.levels": levels}})
    assert [resolved_preset("study1", s)["tiles"]["levels"] for s in settings(spec)] == levels


def test_optional_preset_keys_can_be_swept_on_a_preset_without_them():
    """study1 has no step-size schedule; its keys are still parameters (a typo is not: see below)."""
    spec = check_spec({"preset": "study1", "train": ["a.bag"],
                       "parameters": {"acrl.step_decay_updates": [3000, 10000]}})
    presets = [resolved_preset(spec.preset, setting) for setting in settings(spec)]
    assert [p["acrl"]["step_decay_updates"] for p in presets] == [3000, 10000]
    assert all(p["acrl"]["alpha_mu"] == 0.02 for p in presets)


def test_the_documented_subset_tilings_spec_makes_valid_coders_that_all_see_the_joint_angle():
    """docs/sweeps/subset_tilings.yaml is run as it is (results_history.md): each entry is a valid preset."""
    path = Path(__file__).resolve().parents[4] / "docs" / "sweeps" / "subset_tilings.yaml"
    spec = read_spec(str(path), {"train": ["a.bag"]})
    cells = settings(spec)
    assert len(cells) == 9
    for setting in cells:
        tiles = resolved_preset(spec.preset, setting)["tiles"]
        coder = TileCoder.from_config(tiles)
        assert coder.num_active in (51, 52, 101) and coder.memory_size == 8192
        assert all(level[1][3] > 1 for level in coder.levels)  # the learned joint's angle is tiled


@pytest.mark.parametrize("changes, wording", [
    ({"parameters": {"acrl.alpah_mu": [0.1]}},
     "parameters.acrl.alpah_mu: 'acrl.alpah_mu' is not a parameter"),
    ({"parameters": {"acrl.alpha_mu": {"uniform": [0.1, 0.2]}}}, "a grid takes a list of values"),
    ({"search": "random"}, "samples: a random search needs samples"),
    ({"search": "random", "samples": 2, "parameters": {"acrl.alpha_mu": {"uniform": [0.2, 0.1]}}},
     "the low end must be below the high end"),
    ({"parameters": {"acrl.gamma": [0.9, 1.5]}}, "acrl.gamma=1.5"),
    ({"preset": "study9"}, "no preset 'study9'"),
    ({"seeds": 0}, "seeds"),
    ({"train": []}, "train"),
    ({"parameters": {}}, "parameters"),
    ({"minutes": -1}, "minutes"),
    ({"sedes": 3}, "sedes: unknown key"),
    ({"parameters": {"acrl.alpha_mu": {"normal": [0, 1]}}}, "must be a list of values or a distribution"),
])
def test_bad_specs_are_refused_naming_the_key(changes, wording):
    message = _problems(**changes)
    assert wording in message and "spec.yaml" in message


def test_every_problem_is_listed_at_once():
    message = _problems(minutes=0, batch=0, sedes=1)
    assert "minutes" in message and "batch" in message and "sedes" in message


def test_batches_split_the_seeds():
    assert batches([1, 2, 3, 4, 5], 2) == [[1, 2], [3, 4], [5]]
    assert batches([], 4) == []


def test_the_command_line_reports_a_bad_spec_and_exits_2(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text("preset: study1\ntrain: [a.bag]\nparameters: {acrl.alpha_mu: [0.01]}\nseeds: -2\n")
    assert main([str(spec), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "sweep:" in err and "seeds" in err and str(spec) in err
    assert main(["--preset", "study1", "--train", "a.bag", "--param", "acrl.alpha_mu", "--quiet"]) == 2
    assert "expected PATH=V1,V2" in capsys.readouterr().err
