"""The `fast` learning preset: study 1's levels plus joint-subset levels, a large decaying actor step."""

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
    assert coder.num_active == 71
    assert learner.step_mu == pytest.approx(fast["acrl"]["alpha_mu"] / 71)
    assert learner.step_v == pytest.approx(fast["acrl"]["alpha_v"] / 71)
    # the actor's steps decay with the update count: full at first, a quarter of that at 10 simulated
    # minutes; the critic's stays
    assert learner.step_decay is not None
    assert learner.step_sizes() == (learner.step_v, learner.step_mu, learner.step_sigma)
    learner.updates = 15000  # 10 minutes of 40 ms updates
    step_v, step_mu, step_sigma = learner.step_sizes()
    assert step_mu == pytest.approx(learner.step_mu / 4)
    assert step_sigma == pytest.approx(learner.step_sigma / 4)
    assert step_v == learner.step_v


def test_fast_adds_joint_subset_levels_to_study1s_and_steps_faster():
    fast, study1 = load_preset("fast"), load_preset("study1")
    levels = fast["tiles"]["levels"]
    assert levels[:2] == study1["tiles"]["levels"]
    assert fast["tiles"]["num_signals"] == study1["tiles"]["num_signals"] == 4
    for level in levels[2:]:
        # each added level tiles the learned joint's angle (the last signal), alone or with one other
        resolution = level["resolution"]
        assert resolution[-1] > 1 and sum(r > 1 for r in resolution[:-1]) <= 1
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
