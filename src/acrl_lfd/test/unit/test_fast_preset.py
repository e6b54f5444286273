"""The `fast` learning preset: study 1's tiles with larger, decaying step sizes, beside the thesis's."""

from __future__ import annotations

import pytest

from acrl_lfd.learning.acrl import ACRL
from acrl_lfd.learning.presets import load_preset, preset_names
from acrl_lfd.learning.tiles import TileCoder


def test_fast_loads_and_builds_a_learner():
    assert "fast" in preset_names()
    fast = load_preset("fast")
    coder = TileCoder.from_config(fast["tiles"])
    learner = ACRL.from_config(fast["acrl"], coder.size, coder.num_active)
    assert coder.num_active == 51
    assert learner.alpha_mu == pytest.approx(fast["acrl"]["alpha_mu"] / 51)
    assert learner.alpha_v == pytest.approx(fast["acrl"]["alpha_v"] / 51)
    # the steps decay with the update count: full at first, study 1's actor step by 20 simulated minutes
    assert learner.step_decay is not None
    assert learner.step_sizes() == (learner.alpha_v, learner.alpha_mu, learner.alpha_sigma)
    study1 = load_preset("study1")["acrl"]
    learner.updates = 30000  # 20 minutes of 40 ms updates
    assert learner.step_sizes()[1] <= study1["alpha_mu"] / 51 * (1 + 1e-12)


def test_fast_keeps_study1s_representation_and_steps_faster():
    fast, study1 = load_preset("fast"), load_preset("study1")
    assert fast["tiles"] == study1["tiles"]
    assert fast["acrl"] != study1["acrl"]
    assert fast["acrl"]["alpha_mu"] > study1["acrl"]["alpha_mu"]
    # the critic stays faster than the actor, by at least study 1's ratio: a fast actor with a slow
    # critic is what drifts
    assert fast["acrl"]["alpha_v"] / fast["acrl"]["alpha_mu"] >= (
        study1["acrl"]["alpha_v"] / study1["acrl"]["alpha_mu"]
    )


def test_the_thesis_presets_are_untouched():
    study1, study2 = load_preset("study1")["acrl"], load_preset("study2")["acrl"]
    assert (study1["alpha_v"], study1["alpha_mu"], study1["alpha_sigma_over_alpha_mu"]) == (0.1, 0.02, 0.25)
    assert (study1["gamma"], study1["lambda"], study1["sigma_c"]) == (0.96, 0.7, 1.0)
    assert (study2["alpha_v"], study2["alpha_mu"], study2["alpha_sigma_over_alpha_mu"]) == (0.1, 0.01, 0.5)
    assert (study2["gamma"], study2["lambda"], study2["sigma_c"]) == (0.99, 0.7, 1.0)
