"""The ACRL step-size schedule: which step size each update uses, and that without it nothing changes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from acrl_lfd.agent.policy import Policy
from acrl_lfd.config import ConfigError, check_config
from acrl_lfd.learning.acrl import ACRL
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.step_decay import StepDecay
from acrl_lfd.learning.tiles import TileCoder

CODER = TileCoder(4, [(8, 4)], memory_size=509, hash_seed=1)
BASE = dict(step_v=0.4 / 9, step_mu=0.08 / 9, step_sigma=0.02 / 9, gamma=0.96, lambda_=0.7)


def _states(steps: int, seed: int) -> list:
    rng = np.random.default_rng(seed)
    s = rng.random(4)
    out = []
    for _ in range(steps):
        s = np.clip(s + rng.normal(0.0, 0.03, 4), 0.0, 1.0)
        out.append(s.copy())
    return out


def _run(learner, states, act_every: int = 2) -> None:
    """Drive a learner (ACRL or a group of one) through ``states`` with reward -|s_3 - 0.5|."""
    group = isinstance(learner, ACRLGroup)
    learner.start(CODER.active(states[0]))
    for k, s in enumerate(states[1:]):
        if k % act_every == 0:
            learner.act()
        r = -abs(s[3] - 0.5)
        learner.update([r] if group else r, CODER.active(s))


def test_the_fraction_starts_at_one_halves_at_tau_and_approaches_the_floor():
    decay = StepDecay(tau=1000, floor=0.2)
    assert decay.fraction(0) == 1.0
    assert decay.fraction(1000) == pytest.approx(0.6)  # halfway from 1 to the floor
    assert decay.fraction(3000) == pytest.approx(0.2 + 0.8 * 0.25)
    assert decay.fraction(10**9) == pytest.approx(0.2, abs=1e-6)
    assert StepDecay(50, 0.0, critic=False).fractions(50) == (1.0, 0.5)
    assert StepDecay(50, 0.0).fractions(50) == (0.5, 0.5)


@pytest.mark.parametrize("critic", [True, False])
def test_update_n_uses_the_scheduled_step_sizes(critic):
    """A scheduled learner equals, to the bit, a constant one whose step sizes are set before every update
    to the preset's times the schedule's fraction for that update."""
    tau, floor = 40.0, 0.1
    scheduled = ACRL(CODER.size, step_decay_updates=tau, step_decay_floor=floor, step_decay_critic=critic,
                     seed=5, **BASE)
    reference = ACRL(CODER.size, seed=5, **BASE)
    states = _states(300, 1)
    scheduled.start(CODER.active(states[0]))
    reference.start(CODER.active(states[0]))
    for n, s in enumerate(states[1:]):
        fraction = floor + (1.0 - floor) * tau / (tau + n)
        want = (BASE["step_v"] * (fraction if critic else 1.0), BASE["step_mu"] * fraction,
                BASE["step_sigma"] * fraction)
        assert scheduled.step_sizes() == pytest.approx(want, rel=1e-15)
        reference.step_v, reference.step_mu, reference.step_sigma = scheduled.step_sizes()
        if n % 2 == 0:
            assert scheduled.act() == reference.act()
        x, r = CODER.active(s), -abs(s[3] - 0.5)
        assert scheduled.update(r, x) == reference.update(r, x)
    assert scheduled.updates == len(states) - 1
    for key, value in reference.state_dict().items():
        np.testing.assert_array_equal(scheduled.state_dict()[key], value)
    # and the schedule mattered: a constant learner ends elsewhere
    constant = ACRL(CODER.size, seed=5, **BASE)
    _run(constant, states)
    assert not np.array_equal(constant.state_dict()["u_mu"], scheduled.state_dict()["u_mu"])


def test_the_group_follows_the_same_schedule_as_the_plain_learner():
    kwargs = dict(step_decay_updates=30.0, step_decay_floor=0.25, step_decay_critic=False, **BASE)
    plain = ACRL(CODER.size, seed=7, **kwargs)
    group = ACRLGroup(1, CODER.size, seed=7, **kwargs)
    states = _states(400, 2)
    _run(plain, states)
    _run(group, states)
    assert group.step_sizes() == plain.step_sizes()
    assert group.config() == dict(plain.config(), learners=1)
    for key, value in plain.state_dict().items():
        np.testing.assert_allclose(group.state_dict()[key][0], value, atol=1e-12)


def test_without_a_schedule_nothing_changes():
    """Absent and null are the same (constant steps), and a learner without a schedule stores exactly the
    settings it stored before the option existed."""
    study1 = load_preset("study1")["acrl"]
    assert "step_decay_updates" not in study1
    absent = ACRLGroup.for_coder(study1, CODER, 2, seed=3)
    null = ACRLGroup.for_coder(dict(study1, step_decay_updates=None, step_decay_floor=0.5), CODER, 2, seed=3)
    assert absent.step_decay is None and null.step_decay is None
    assert "updates" not in absent.config() and "step_decay_updates" not in absent.config()
    rng = np.random.default_rng(0)
    x = CODER.active_batch(rng.random((2, 4)))
    absent.start(x)
    null.start(x)
    for _ in range(200):
        np.testing.assert_array_equal(absent.act(), null.act())
        x = CODER.active_batch(rng.random((2, 4)))
        rewards = -rng.random(2)
        np.testing.assert_array_equal(absent.update(rewards, x), null.update(rewards, x))
        assert absent.step_sizes() == (absent.step_v, absent.step_mu, absent.step_sigma)
    assert absent.config() == null.config()


def test_a_restored_learner_continues_its_schedule(tmp_path):
    """The update count is saved with the settings (in a policy file too), so a restored learner takes
    the step sizes the original would take next; a seed's member of a batch keeps the count as well."""
    kwargs = dict(step_decay_updates=25.0, step_decay_floor=0.1, **BASE)
    original = ACRLGroup(2, CODER.size, seed=[4, 6], **kwargs)
    rng = np.random.default_rng(1)
    x = CODER.active_batch(rng.random((2, 4)))
    original.start(x)
    for _ in range(120):
        original.act()
        x = CODER.active_batch(rng.random((2, 4)))
        original.update(-rng.random(2), x)
    assert original.config()["updates"] == 120
    member = original.member(1)
    assert member.updates == 120 and member.step_sizes() == original.step_sizes()
    restored = ACRLGroup.from_arrays(original.config(), original.state_dict(), seed=4)
    assert restored.step_sizes() == original.step_sizes()
    # through a policy file
    metadata = {"joints": ["hand"], "preset": "fast"}
    path = str(tmp_path / "policy.npz")
    Policy(metadata, CODER, member).save(path)
    with np.load(path, allow_pickle=False) as data:
        saved = json.loads(str(data["metadata"]))["learners"]
    assert saved["updates"] == 120 and saved["step_decay_updates"] == 25.0
    again = ACRLGroup.from_arrays(saved, member.state_dict())
    assert again.step_sizes() == member.step_sizes()


def test_bad_schedule_settings_are_refused():
    with pytest.raises(ValueError, match="step_decay_updates must be > 0"):
        ACRL(CODER.size, step_decay_updates=0.0, **BASE)
    with pytest.raises(ValueError, match="step_decay_floor must be in"):
        ACRLGroup(1, CODER.size, step_decay_updates=10.0, step_decay_floor=1.5, **BASE)
    with pytest.raises(ValueError, match="step_decay_critic"):
        ACRL(CODER.size, step_decay_updates=10.0, step_decay_critic="yes", **BASE)
    with pytest.raises(ValueError, match="updates must be an integer"):
        ACRLGroup.from_arrays(dict(ACRLGroup(1, CODER.size, step_decay_updates=5.0, **BASE).config(),
                                   updates=-3), {})
    presets = {"p": {"tiles": load_preset("study1")["tiles"],
                     "acrl": dict(load_preset("study1")["acrl"], step_decay_updates=-1, step_decay_floor=2,
                                  step_decay_critic="no")}}
    with pytest.raises(ConfigError) as caught:
        check_config("learning.yaml", presets, "presets.yaml")
    text = str(caught.value)
    for key in ("p.acrl.step_decay_updates", "p.acrl.step_decay_floor", "p.acrl.step_decay_critic"):
        assert key in text
