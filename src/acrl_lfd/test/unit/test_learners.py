"""TD(lambda) and ACRL: gradients, sparse traces against dense ones, the sigma floor, learning."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from acrl_lfd.learning.acrl import ACRL
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.td import TDLambda, TDLambdaGroup
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.learning.traces import ActiveTraces, DeferredTraces, repeat_chain


class DenseACRL:
    """The same algorithm written plainly: dense traces over every feature, no cutoff."""

    def __init__(self, n, step_v, step_mu, step_sigma, gamma, lambda_, sigma_c, sigma_min):
        self.w, self.u_mu, self.u_sigma = np.zeros(n), np.zeros(n), np.zeros(n)
        self.e_v, self.e_mu, self.e_sigma = np.zeros(n), np.zeros(n), np.zeros(n)
        self.a_v, self.a_mu, self.a_s = step_v, step_mu, step_sigma
        self.gamma, self.lam, self.sigma_c, self.sigma_min, self.n = gamma, lambda_, sigma_c, sigma_min, n

    def policy(self, x):
        mu = self.u_mu @ x
        return mu, max(math.exp(self.u_sigma @ x + math.log(self.sigma_c)), self.sigma_min)

    def update(self, ids, a, r, ids_next):
        x = np.bincount(ids, minlength=self.n).astype(float)
        x1 = np.bincount(ids_next, minlength=self.n).astype(float)
        mu, sigma = self.policy(x)
        delta = r + self.gamma * self.w @ x1 - self.w @ x
        gl = self.gamma * self.lam
        self.e_v = gl * self.e_v + x
        self.w += self.a_v * delta * self.e_v
        self.e_mu = gl * self.e_mu + (a - mu) * x
        self.u_mu += self.a_mu * delta * self.e_mu
        self.e_sigma = gl * self.e_sigma + ((a - mu) ** 2 - sigma**2) * x
        self.u_sigma += self.a_s * delta * self.e_sigma
        return delta


class DenseTD:
    def __init__(self, n, step, gamma, lambda_, true_online):
        self.w, self.e, self.n = np.zeros(n), np.zeros(n), n
        self.step, self.gamma, self.lam, self.true_online, self.v_old = (
            step,
            gamma,
            lambda_,
            true_online,
            0.0,
        )

    def update(self, ids, c, ids_next):
        x = np.bincount(ids, minlength=self.n).astype(float)
        x1 = np.bincount(ids_next, minlength=self.n).astype(float)
        v, v1 = self.w @ x, self.w @ x1
        delta = c + self.gamma * v1 - v
        gl = self.gamma * self.lam
        if self.true_online:
            self.e = gl * self.e + (1 - self.step * gl * (self.e @ x)) * x
            self.w += self.step * (delta + v - self.v_old) * self.e - self.step * (v - self.v_old) * x
            self.v_old = v1
        else:
            self.e = gl * self.e + x
            self.w += self.step * delta * self.e
        return delta


def _stream(coder, steps, seed):
    """Slowly drifting normalized signals, like a joint state sampled every 40 ms."""
    rng = np.random.default_rng(seed)
    s = rng.random(coder.num_signals)
    for _ in range(steps):
        s = np.clip(s + rng.normal(0.0, 0.03, coder.num_signals), 0.0, 1.0)
        yield s.copy()


def _params():
    return dict(step_v=0.1 / 21, step_mu=0.05 / 21, step_sigma=0.02 / 21, gamma=0.95, lambda_=0.8)


@pytest.mark.parametrize(
    "cutoff,tol,hashed", [(1e-14, 1e-10, True), (1e-4, 2e-3, True), (1e-14, 1e-10, False)]
)
def test_sparse_traces_match_dense(cutoff, tol, hashed):
    # a small hash memory, so that collisions (repeated indices) are exercised too; unhashed, the compact
    # arrays start small so that they grow while learning
    coder = TileCoder(2, [(10, 5), (10, 3)], memory_size=97 if hashed else None, hash_seed=3)
    sparse = ACRL(coder.size, sigma_c=0.5, trace_cutoff=cutoff, seed=11, repeats=hashed, **_params())
    dense = DenseACRL(coder.size, sigma_c=0.5, sigma_min=0.01, **_params())
    states = list(_stream(coder, 400, 2))
    ids = coder.active(states[0])
    sparse.start(ids)
    collided = False
    for s in states[1:]:
        ids_next = coder.active(s)
        collided |= np.unique(ids_next).size < ids_next.size or not hashed
        a = sparse.act()
        r = -abs(s[0] - s[1])
        d_dense = dense.update(ids, a, r, ids_next)
        d_sparse = sparse.update(r, ids_next)
        assert d_sparse == pytest.approx(d_dense, abs=tol)
        ids = ids_next
    assert collided
    got = sparse.state_dict()
    np.testing.assert_allclose(got["w"], dense.w, atol=tol)
    np.testing.assert_allclose(got["u_mu"], dense.u_mu, atol=tol)
    np.testing.assert_allclose(got["u_sigma"], dense.u_sigma, atol=tol)
    mu, sigma = dense.policy(np.bincount(ids, minlength=coder.size).astype(float))
    assert sparse.mu == pytest.approx(mu, abs=tol)
    assert sparse.sigma == pytest.approx(sigma, abs=tol)
    if cutoff > 1e-10:
        traced = sparse.traces.dense(coder.size)
        for mine, theirs in zip(traced, (dense.e_v, dense.e_mu, dense.e_sigma)):
            assert np.abs(mine - theirs).max() < 10 * cutoff
        assert sparse.num_traced < coder.size


@pytest.mark.parametrize("store, cull_interval",
                         [(ActiveTraces, 8), (DeferredTraces, 8), (DeferredTraces, 300)])
@pytest.mark.parametrize("capacity", [16, 1024])
def test_the_fast_group_matches_dense_through_rescaling(store, cull_interval, capacity):
    """gamma lambda = 0.25: the group's shared trace scale reaches its limit every ~200 steps and is
    renormalized (the deferred store folds at every cull, and between culls when the scale gets small);
    its compact arrays start small, so that they grow while learning."""
    coder = TileCoder(2, [(6, 4)], memory_size=None)
    params = dict(step_v=0.2 / 7, step_mu=0.1 / 7, step_sigma=0.05 / 7, gamma=0.5, lambda_=0.5)
    group = ACRLGroup(1, coder.size, sigma_c=0.5, trace_cutoff=1e-300, seed=3, repeats=False, **params)
    group._traces = store(3, 1, coder.size, 1e-300, cull_interval, repeats=False, capacity=capacity)
    dense = DenseACRL(coder.size, sigma_c=0.5, sigma_min=0.01, **params)
    states = list(_stream(coder, 700, 5))
    ids = coder.active(states[0])
    group.start(ids)
    for s in states[1:]:
        ids_next = coder.active(s)
        a = float(group.act()[0])
        r = -abs(s[0] - s[1])
        delta = dense.update(ids, a, r, ids_next)
        assert group.update([r], ids_next)[0] == pytest.approx(delta, abs=1e-10)
        ids = ids_next
    np.testing.assert_allclose(group.state_dict()["u_mu"][0], dense.u_mu, atol=1e-10)
    np.testing.assert_allclose(group._traces.dense_traces()[1], dense.e_mu, atol=1e-12)


@pytest.mark.parametrize("true_online", [False, True])
def test_sparse_td_matches_dense(true_online):
    coder = TileCoder(2, [(8, 4)], memory_size=61, hash_seed=5)
    sparse = TDLambda(coder.size, 0.3 / 9, 0.9, 0.8, trace_cutoff=1e-14, true_online=true_online)
    dense = DenseTD(coder.size, 0.3 / 9, 0.9, 0.8, true_online)
    states = list(_stream(coder, 300, 4))
    ids = coder.active(states[0])
    sparse.start(ids)
    for s in states[1:]:
        ids_next = coder.active(s)
        assert sparse.update(s[0], ids_next) == pytest.approx(dense.update(ids, s[0], ids_next), abs=1e-10)
        ids = ids_next
    np.testing.assert_allclose(sparse.state_dict()["w"], dense.w, atol=1e-10)


def test_grad_log_pi_matches_finite_differences():
    coder = TileCoder(2, [(4, 3)], memory_size=None)
    rng = np.random.default_rng(0)
    base = ACRL(coder.size, 0.01, 0.01, 0.01, 0.9, 0.7, sigma_c=0.7, seed=0)
    arrays = {k: rng.normal(0, 0.1, coder.size) for k in ("w", "u_mu", "u_sigma")}
    learner = ACRL.from_arrays(base.config(), arrays)
    x = coder.active([0.3, 0.8])
    a = 0.4
    g_mu, g_sigma = learner.grad_log_pi(a, x)
    eps = 1e-6
    for key, grad in (("u_mu", g_mu), ("u_sigma", g_sigma)):
        for i in [*x[:3], int(np.setdiff1d(np.arange(coder.size), x)[0])]:
            plus = {k: v.copy() for k, v in arrays.items()}
            minus = {k: v.copy() for k, v in arrays.items()}
            plus[key][i] += eps
            minus[key][i] -= eps
            fd = (
                ACRL.from_arrays(base.config(), plus).log_prob(a, x)
                - ACRL.from_arrays(base.config(), minus).log_prob(a, x)
            ) / (2 * eps)
            assert grad[i] == pytest.approx(fd, rel=1e-6, abs=1e-8)
    # the learner's actor features are the gradient scaled by sigma^2
    mu, sigma = learner.policy(x)
    assert g_mu[x[0]] * sigma**2 == pytest.approx(a - mu)
    assert g_sigma[x[0]] * sigma**2 == pytest.approx((a - mu) ** 2 - sigma**2)


def test_sigma_never_below_floor():
    coder = TileCoder(2, [(8, 4)], memory_size=None)
    # a large deviation step and a reward that punishes exploration drive sigma down hard
    learner = ACRL(coder.size, 0.1 / 9, 0.01 / 9, 5.0 / 9, 0.9, 0.7, sigma_c=1.0, sigma_min=0.01, seed=2)
    states = list(_stream(coder, 3000, 7))
    learner.start(coder.active(states[0]))
    lowest = np.inf
    for s in states[1:]:
        a = learner.act()
        learner.update(-abs(a - learner.mu) * 10.0, coder.active(s))
        lowest = min(lowest, learner.sigma, learner.policy(coder.active(s))[1])
    assert lowest >= 0.01
    assert lowest == pytest.approx(0.01)  # the floor was actually reached
    floored = ACRL.from_arrays(
        learner.config(),
        {"w": np.zeros(coder.size), "u_mu": np.zeros(coder.size), "u_sigma": np.full(coder.size, -50.0)},
    )
    assert floored.policy(coder.active([0.5, 0.5]))[1] == 0.01


def _track(learner, coder, steps, learn, t0):
    """Drive one joint to a target that is a function of the (elbow) state; return the mean |error|."""
    dt, vmax = 0.04, 2.0
    elbow = lambda t: 0.5 + 0.4 * math.sin(2 * math.pi * t * dt / 4.0)  # noqa: E731
    theta = 0.5
    learner.start(coder.active([elbow(t0), theta]))
    errors = []
    for t in range(t0, t0 + steps):
        a = learner.act() if learn else learner.mu
        theta = min(max(theta + min(max(a, -vmax), vmax) * dt, 0.0), 1.0)
        target = 1.0 - elbow(t + 1)
        r = -abs(target - theta)
        errors.append(-r)
        x = coder.active([elbow(t + 1), theta])
        if learn:
            learner.update(r, x)
        else:
            learner.start(x)
    return float(np.mean(errors))


def test_acrl_learns_a_tracking_task():
    coder = TileCoder(2, [(16, 6)])
    m = coder.num_active
    learner = ACRL(coder.size, 0.1 / m, 0.3 / m, 0.1 / m, gamma=0.9, lambda_=0.7, sigma_c=0.5, seed=0)
    before = _track(learner, coder, 500, False, 0)
    for episode in range(10):
        _track(learner, coder, 1000, True, 1000 * episode)
    after = _track(learner, coder, 500, False, 7)
    assert before > 0.2
    assert after < 0.05  # rad, mean absolute tracking error of the deterministic policy
    assert after < 0.25 * before


def test_td_converges_to_the_analytic_value_on_a_chain():
    """A deterministic 5-state ring with rewards r_i: v = (I - gamma P)^-1 r."""
    n, gamma = 5, 0.8
    rewards = np.array([1.0, 0.0, -0.5, 2.0, 0.3])
    p = np.roll(np.eye(n), 1, axis=1)
    expected = np.linalg.solve(np.eye(n) - gamma * p, p @ rewards)
    for true_online in (False, True):
        td = TDLambda(n, 0.1, gamma, 0.7, trace_cutoff=1e-12, true_online=true_online)
        s = 0
        td.start(np.array([s]))
        for _ in range(5000):
            s1 = (s + 1) % n
            td.update(rewards[s1], np.array([s1]))
            s = s1
        got = np.array([td.predict(np.array([i])) for i in range(n)])
        np.testing.assert_allclose(got, expected, atol=1e-6)


def test_td_random_walk_chain():
    """A 7-state random walk with reflecting ends and a reward for entering the right end.

    Eight independent walks, one learner each (a group), averaged: TD with a constant step size hovers
    around the fixed point, and the average hovers less.
    """
    n, gamma, walkers = 7, 0.9, 8
    p = np.zeros((n, n))
    for i in range(n):
        p[i, max(i - 1, 0)] += 0.5
        p[i, min(i + 1, n - 1)] += 0.5
    r_in = np.zeros(n)
    r_in[-1] = 1.0
    expected = np.linalg.solve(np.eye(n) - gamma * p, p @ r_in)
    rng = np.random.default_rng(0)
    td = TDLambdaGroup(walkers, n, 0.01, gamma, 0.5, trace_cutoff=1e-10, repeats=False)
    s = np.full(walkers, 3)
    td.start(s[:, None])
    for _ in range(12000):
        s = np.clip(s + rng.choice([-1, 1], walkers), 0, n - 1)
        td.update(r_in[s], s[:, None])
    got = np.mean([td.predict(np.full((walkers, 1), i)) for i in range(n)], axis=1)
    np.testing.assert_allclose(got, expected, atol=0.1 * expected.max())


def test_round_trip_and_reproducibility():
    preset = load_preset("study1")
    coder = TileCoder.from_config(preset["tiles"])

    def run(seed):
        learner = ACRL.from_config(preset["acrl"], coder.size, coder.num_active, seed=seed)
        states = list(_stream(coder, 200, 1))
        learner.start(coder.active(states[0]))
        actions = []
        for s in states[1:]:
            actions.append(learner.act())
            learner.update(-abs(s[3] - 0.5), coder.active(s))
        return learner, actions

    a, acts_a = run(4)
    _, acts_b = run(4)
    _, acts_c = run(5)
    assert acts_a == acts_b
    assert acts_a != acts_c
    config = json.loads(json.dumps(a.config()))
    restored = ACRL.from_arrays(config, a.state_dict())
    x = coder.active(np.full(4, 0.4))
    assert restored.policy(x) == a.policy(x)
    assert restored.predict(x) == a.predict(x)
    assert a.config()["step_v"] == pytest.approx(0.1 / 51)
    assert a.config()["step_sigma"] == pytest.approx(0.25 * 0.02 / 51)


def test_bad_input_gives_clear_errors():
    learner = ACRL(10, 0.1, 0.1, 0.1, 0.9, 0.7)
    with pytest.raises(RuntimeError, match="start"):
        learner.act()
    learner.hold(0.5)
    with pytest.raises(RuntimeError, match="start"):
        learner.update(0.0, np.array([1, 2]))
    learner.start(np.array([1, 2]))
    with pytest.raises(RuntimeError, match="act"):
        learner.update(0.0, np.array([1, 2]))
    learner.act()
    with pytest.raises(ValueError, match="finite"):
        learner.update(float("nan"), np.array([1, 2]))
    with pytest.raises(ValueError, match="range"):
        learner.update(0.0, np.array([1, 10]))
    with pytest.raises(ValueError, match="integer"):
        learner.update(0.0, np.array([0.5]))
    with pytest.raises(ValueError, match="shape"):
        ACRL.from_arrays(learner.config(), {"w": np.zeros(3), "u_mu": np.zeros(10), "u_sigma": np.zeros(10)})
    with pytest.raises(ValueError, match="gamma"):
        TDLambda(10, 0.1, 1.5, 0.7)


@pytest.mark.parametrize("cull_interval,hashed", [(1, True), (5, True), (8, False)])
def test_group_equals_independent_learners(cull_interval, hashed):
    """Three learners updated together give what three separate learners give for the same actions."""
    coder = TileCoder(3, [(8, 6), (4, 3)], memory_size=5003 if hashed else None, hash_seed=2)
    params = dict(_params(), lambda_=0.95)
    kwargs = dict(sigma_c=0.5, trace_cutoff=1e-5, cull_interval=cull_interval, repeats=hashed, **params)
    group = ACRLGroup(3, coder.size, seed=0, **kwargs)
    # start the compact arrays small, so that growing them is exercised too
    group._traces = group.TRACES(3, 3, coder.size, 1e-5, cull_interval, repeats=hashed, capacity=16)
    singles = [ACRL(coder.size, seed=j, **kwargs) for j in range(3)]
    streams = [list(_stream(coder, 700, 10 + j)) for j in range(3)]
    x = np.stack([coder.active(streams[j][0]) for j in range(3)])
    group.start(x)
    for j, learner in enumerate(singles):
        learner.start(x[j])
    rng = np.random.default_rng(1)
    for t in range(1, 700):
        if t % 3 == 1:
            actions = rng.normal(0.0, 0.7, 3)
            group.hold(actions)
            for j, learner in enumerate(singles):
                learner.hold(actions[j])
        x = np.stack([coder.active(streams[j][t]) for j in range(3)])
        rewards = -np.abs(x[:, 0] % 7 - 3.0) / 3.0
        deltas = group.update(rewards, x)
        for j, learner in enumerate(singles):
            assert learner.update(rewards[j], x[j]) == pytest.approx(deltas[j], abs=1e-12)
    np.testing.assert_allclose(group.mu, [s.mu for s in singles], atol=1e-12)
    np.testing.assert_allclose(group.sigma, [s.sigma for s in singles], atol=1e-12)
    state = group.state_dict()
    for j, learner in enumerate(singles):
        for key, value in learner.state_dict().items():
            np.testing.assert_allclose(state[key][j], value, atol=1e-12)
    assert group._traces.capacity > 16
    assert group._traces.layout > 0


def test_td_group_matches_singles_true_online():
    coder = TileCoder(3, [(6, 4)], memory_size=None)
    group = TDLambdaGroup(
        2, coder.size, 0.2 / 7, 0.9, 0.9, trace_cutoff=1e-9, true_online=True, repeats=False
    )
    singles = [TDLambda(coder.size, 0.2 / 7, 0.9, 0.9, trace_cutoff=1e-9, true_online=True) for _ in range(2)]
    states = list(_stream(coder, 500, 3))
    x = coder.active(states[0])
    group.start(np.stack([x, x]))
    for s in singles:
        s.start(x)
    for st in states[1:]:
        x = coder.active(st)
        d = group.update([st[0], st[1]], np.stack([x, x]))
        assert singles[0].update(st[0], x) == pytest.approx(d[0], abs=1e-12)
        assert singles[1].update(st[1], x) == pytest.approx(d[1], abs=1e-12)


def test_a_refused_update_changes_nothing():
    coder = TileCoder(2, [(8, 4)], memory_size=None)
    kwargs = dict(sigma_c=0.5, seed=4, **_params())
    a, b = ACRL(coder.size, **kwargs), ACRL(coder.size, **kwargs)
    states = list(_stream(coder, 60, 6))
    for learner in (a, b):
        learner.start(coder.active(states[0]))
    for k, s in enumerate(states[1:]):
        x = coder.active(s)
        actions = a.act(), b.act()
        if k % 10 == 5:
            with pytest.raises(ValueError):
                a.update(-0.1, np.array([0, coder.size]))
            with pytest.raises(ValueError):
                a.update(float("inf"), x)
        assert a.update(-s[0], x) == b.update(-s[0], x)
        assert actions[0] == actions[1]
    np.testing.assert_array_equal(a.state_dict()["u_mu"], b.state_dict()["u_mu"])


def test_repeat_chain_counts_every_occurrence():
    rng = np.random.default_rng(0)
    marks = np.zeros(8, dtype=np.intp)
    for _ in range(200):
        positions = rng.integers(0, 8, size=rng.integers(1, 12))
        values = rng.normal(size=positions.size)
        got = np.zeros(8)
        got[positions] += values
        for lost in repeat_chain(positions, marks):
            got[positions[lost]] += values[lost]
        want = np.zeros(8)
        np.add.at(want, positions, values)
        np.testing.assert_allclose(got, want)
    assert repeat_chain(np.array([4, 1, 6]), marks) == []


@pytest.mark.parametrize("preset", ["study1", "study2"])
def test_the_plain_learner_and_a_group_of_one_take_the_same_actions(preset):
    """ACRL (the algorithm as written) and ACRLGroup (the fast path) are one algorithm: same seed, same run"""
    config = load_preset(preset)
    coder = TileCoder(4, [(8, 4)], memory_size=509, hash_seed=1)
    plain = ACRL.for_coder(config["acrl"], coder, seed=7)
    group = ACRLGroup.for_coder(config["acrl"], coder, 1, seed=7)
    states = list(_stream(coder, 400, 8))
    plain.start(coder.active(states[0]))
    group.start(coder.active(states[0]))
    for k, s in enumerate(states[1:]):
        if k % 2 == 0:  # an action persists for two updates, as in training
            assert plain.act() == pytest.approx(float(group.act()[0]), abs=1e-12)
        x = coder.active(s)
        r = -abs(s[3] - 0.5)
        assert plain.update(r, x) == pytest.approx(float(group.update([r], x)[0]), abs=1e-12)
    assert plain.config() == {k: v for k, v in group.config().items() if k != "learners"}
    for key, value in plain.state_dict().items():
        np.testing.assert_allclose(group.state_dict()[key][0], value, atol=1e-12)
    assert plain.num_traced == group.num_traced
