"""GVF predictions on TD(lambda), and the learning presets."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from acrl_lfd.learning.acrl import ACRL
from acrl_lfd.learning.presets import load_preset, preset_names
from acrl_lfd.learning.td import Horde
from acrl_lfd.learning.tiles import TileCoder
from bento_common.validation import ConfigError


def test_presets_carry_the_thesis_parameters():
    assert {"study1", "study2", "gvf"} <= set(preset_names())
    s1, s2, g = load_preset("study1"), load_preset("study2"), load_preset("gvf")
    assert s1["acrl"]["gamma"] == 0.96 and s2["acrl"]["gamma"] == 0.99
    assert s1["acrl"]["lambda"] == s2["acrl"]["lambda"] == 0.7
    assert s1["acrl"]["sigma_min"] == 0.01
    c2 = TileCoder.from_config(s2["tiles"])
    learner = ACRL.from_config(s2["acrl"], c2.size, c2.num_active)
    assert learner.step_v == pytest.approx(0.1 / 321)
    assert learner.step_mu == pytest.approx(0.01 / 321)
    assert learner.step_sigma == pytest.approx(0.5 * 0.01 / 321)
    assert g["td"]["gamma"] == 0.99
    with pytest.raises(KeyError, match="study1"):
        load_preset("study3")
    broken = dict(s1["acrl"], alpha_mu_typo=0.1)
    del broken["alpha_mu"]
    with pytest.raises(ValueError, match="alpha_mu"):
        ACRL.from_config(broken, 10, 2)


def test_load_preset_from_a_user_file(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(
        "tiny:\n  tiles: {num_signals: 1, levels: [{tilings: 2, resolution: 3}]}\n"
        "  td: {alpha: 0.1, gamma: 0.9, lambda: 0.5}\n"
    )
    assert load_preset("tiny", path)["tiles"]["num_signals"] == 1
    path.write_text("broken:\n  acrl: {}\n")
    with pytest.raises(ValueError, match="tiles"):
        load_preset("broken", path)


def test_every_problem_of_a_presets_file_is_named_with_its_key(tmp_path):
    path = tmp_path / "presets.yaml"
    path.write_text(
        "fast:\n"
        "  tiles: {num_signals: 2, levels: [{tilings: 4, resolution: [3, 4, 5]}], offsets: diagonal}\n"
        "  acrl: {alpha_v: 0.1, alpha_mu: -0.02, alpha_sigma_over_alpha_mu: 0.25, gamma: 1.5, lambda: 0.7,\n"
        "         sigma_c: 1.0, sigma_min: 0.01, sigma_max: 0.001}\n"
        "lonely:\n  tiles: {num_signals: 1, levels: [{tilings: 2, resolution: 3}]}\n"
    )
    with pytest.raises(ConfigError) as caught:
        load_preset("fast", path)
    assert caught.value.source == str(path)
    assert caught.value.problems == [
        "fast.tiles.levels[0].resolution: has 3 entries for 2 signals",
        "fast.tiles.offsets: 'diagonal' is not one of 'uniform', 'asymmetric'",
        "fast.acrl.alpha_mu: must be above 0, got -0.02",
        "fast.acrl.gamma: must be at most 1, got 1.5",
        "fast.acrl.sigma_max: must be above sigma_min (0.01), got 0.001",
        "lonely: needs an 'acrl' or a 'td' section",
    ]


def test_the_packaged_configuration_files_pass_their_schemas():
    from acrl_lfd.config import load_config

    for name in ("lfd.yaml", "subject.yaml"):
        assert load_config(name)
    assert preset_names() == ["fast", "gvf", "study1", "study2"]


def test_gvf_normalized_prediction_returns_to_signal_units():
    horde = Horde.from_preset(
        load_preset("gvf"), ["wrist_flexion", "hand"], ["wrist_flexion/angle", "hand/angle"]
    )
    assert horde.coder.num_active == 33
    rng = np.random.default_rng(0)
    for _ in range(3000):
        horde.update(rng.random(4) * 0.05 + 0.5, [0.7, -0.2])
    g = horde.gvfs[0]
    assert g.prediction == pytest.approx(0.7 / (1 - 0.99), rel=0.05)
    np.testing.assert_allclose(horde.normalized(), [0.7, -0.2], rtol=0.05)
    assert g.timescale(0.04) == pytest.approx(4.0)


def test_gvf_anticipates_a_periodic_cumulant():
    """Predicting a sine from its phase: P(1-gamma) anticipates the signal, as a discounted future average."""
    preset = load_preset("gvf")
    horde = Horde.from_preset(preset, ["angle"], ["angle"])
    period, gamma = 200, preset["td"]["gamma"]
    cum = lambda t: 0.5 + 0.4 * math.sin(2 * math.pi * t / period)  # noqa: E731
    state = lambda t: [(t % period) / period, 0.5, 0.5, 0.5]  # noqa: E731
    for t in range(period * 60):
        horde.update(state(t), [cum(t)])
    # analytic: sum_k (1 - gamma) gamma^k c(t + 1 + k) for a sine has amplitude 0.4 (1-g)/|1 - g e^{iw}|
    w = 2 * math.pi / period
    gain = (1 - gamma) / abs(1 - gamma * complex(math.cos(w), math.sin(w)))
    future = (1 - gamma) * gamma ** np.arange(2000)
    preds, truths = [], []
    for t in range(period * 60, period * 62):
        preds.append(horde.update(state(t), [cum(t)])[0])
        ahead = 0.5 + 0.4 * np.sin(2 * math.pi * (t + 1 + np.arange(2000)) / period)
        truths.append(float(future @ ahead))
    err = np.abs(np.array(preds) - np.array(truths)).max()
    assert err < 0.1 * 0.4 * gain + 0.02
    assert np.ptp(preds) == pytest.approx(2 * 0.4 * gain, rel=0.2)


def test_horde_round_trip():
    horde = Horde.from_preset(load_preset("gvf"), ["a", "b"], ["x/angle", "y/angle"])
    rng = np.random.default_rng(3)
    for _ in range(200):
        horde.update(rng.random(4), rng.random(2))
    config = json.loads(json.dumps(horde.config()))
    restored = Horde.from_arrays(config, horde.state_dict())
    probe = rng.random(4)
    x = np.broadcast_to(horde.coder.active(probe), (2, horde.coder.num_active))
    np.testing.assert_array_equal(restored.td.predict(x), horde.td.predict(x))
    assert restored.names == ["a", "b"] and restored.cumulants == ["x/angle", "y/angle"]
