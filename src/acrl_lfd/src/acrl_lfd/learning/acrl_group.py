"""The fast form of ACRL: several independent learners updated in the same numpy calls.

One learner per learned joint, or a batch of independent runs in lockstep (a block of the learned joints
per seed); the arithmetic per learner is :class:`~acrl_lfd.learning.acrl.ACRL`'s, which the tests check it
against step by step. The features of every learner live in one shared trace store with a deferred weight
step (:class:`~acrl_lfd.learning.traces.DeferredTraces`), so an update touches only the active features.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.learning.acrl import LOG_2PI, ACRLSettings, acrl_parameters
from acrl_lfd.learning.group import (
    DEFAULT_CULL_INTERVAL,
    DEFAULT_TRACE_CUTOFF,
    ArrayCopy,
    BlockNoise,
    LearnerGroup,
    finite_vector,
    lambda_renamed,
)
from acrl_lfd.learning.traces import DeferredTraces


def batch_seeds(seed: Any) -> int | list | None:
    """A group's ``seed``: None, one int, or a list of ints (one per equal block of the learners)."""
    if seed is None or isinstance(seed, (int, np.integer)):
        return None if seed is None else int(seed)
    return [int(s) for s in seed]


class ACRLGroup(ACRLSettings, LearnerGroup):
    """Independent continuous actor-critic learners (one per learned joint), updated together.

    The learners can also be a batch of independent runs that share their settings (the seeds of one
    parameter study, each with the learned joints): with a sequence of ``seeds``, the learners are split
    into that many equal blocks, in order, and each block draws its action noise from its own generator,
    exactly as a group of one block's learners with that seed does, so that every run's result is the
    one it has alone. :meth:`member` gives one block as a group of its own.

    Args:
        learners: how many learners (each with its own critic, policy, traces).
        num_features: length of each weight vector (``TileCoder.size``).
        seed: seed of the action noise (``np.random.default_rng``), or one seed per block of a batch.
        the others: see :class:`~acrl_lfd.learning.acrl.ACRLSettings`.
    """

    ROWS = 3  # critic w, mean u_mu, deviation u_sigma; with the traces e_v, e_mu, e_sigma
    TRACES = DeferredTraces

    def __init__(
        self, learners: int, num_features: int, step_v: float, step_mu: float, step_sigma: float,
        gamma: float, lambda_: float, trace_cutoff: float = DEFAULT_TRACE_CUTOFF,
        cull_interval: int = DEFAULT_CULL_INTERVAL, repeats: bool = True,
        seed: int | Sequence[int] | None = None, **settings: Any,
    ) -> None:
        super().__init__(learners, num_features, trace_cutoff, cull_interval, repeats)
        self._settle(step_v, step_mu, step_sigma, gamma, lambda_, **settings)
        self.seed = batch_seeds(seed)
        self._noise = BlockNoise(self.seed, self.learners)
        self.block = self._noise.block  # learners per seed
        self._log_sigma_c = math.log(self.sigma_c)
        self._log_sigma_max = math.log(self.sigma_max)
        self._steps = np.array([[self.step_v], [self.step_mu], [self.step_sigma]])
        self._steps_now = self._steps.copy()  # this update's, with a schedule
        self._coef = np.zeros((3, self.learners))
        self._grad = np.ones((3, self.learners))
        n = self.learners
        self._mu, self._sigma = np.zeros(n), np.full(n, self.sigma_c)
        self._sigma2 = self._sigma * self._sigma
        self._action: np.ndarray | None = None

    @classmethod
    def from_config(cls, config: Mapping[str, Any], learners: int, num_features: int, num_active: int,
                    seed: int | None = None, repeats: bool = True) -> ACRLGroup:
        """Build from a preset's ``acrl`` mapping; its step sizes are numerators over ``num_active``."""
        return cls(learners, num_features, **acrl_parameters(config, num_active), repeats=repeats, seed=seed)

    @classmethod
    def for_coder(
        cls, config: Mapping[str, Any], coder: Any, learners: int, seed: int | None = None
    ) -> ACRLGroup:
        """Build for a :class:`~acrl_lfd.learning.tiles.TileCoder` (its size, m, and whether it hashes)."""
        return cls.from_config(
            config, learners, coder.size, coder.num_active, seed, coder.memory_size is not None
        )

    def config(self) -> dict:
        """:meth:`ACRLSettings.config` with the number of learners, for :meth:`from_arrays`."""
        return {"learners": self.learners, **super().config()}

    # -- policy -------------------------------------------------------------------------------------------

    def _sigma_of(self, u_sigma_x: np.ndarray) -> np.ndarray:
        log_sigma = u_sigma_x + self._log_sigma_c
        np.minimum(log_sigma, self._log_sigma_max, out=log_sigma)
        np.exp(log_sigma, out=log_sigma)
        return np.maximum(log_sigma, self.sigma_min, out=log_sigma)

    def policy(self, x: Any) -> tuple[np.ndarray, np.ndarray]:
        """(mu, sigma) of every learner's policy at features ``x`` (learners, m), without learning."""
        sums = self._read(x)
        return sums[1], self._sigma_of(sums[2])

    def mean_action(self, x: Any = None) -> np.ndarray:
        """The policy means at ``x`` (default: the current state): the deterministic deployed actions."""
        return self._mu.copy() if x is None else self.policy(x)[0]

    def log_prob(self, actions: Any, x: Any) -> np.ndarray:
        """log pi(a_j | x_j) of each learner's Gaussian policy."""
        mu, sigma = self.policy(x)
        z = (finite_vector("action", actions, self.learners) - mu) / sigma
        return -0.5 * z * z - np.log(sigma) - 0.5 * LOG_2PI

    def grad_log_pi(self, actions: Any, x: Any) -> tuple[np.ndarray, np.ndarray]:
        """Dense gradients of log pi(a | x) with respect to u_mu and u_sigma, each (learners, num_features).

        ``(a - mu) / sigma^2 x`` and ``((a - mu)^2 / sigma^2 - 1) x``, the latter zero where sigma sits on its
        floor or ceiling. The learner's actor features are these times sigma^2.
        """
        sums = self._read(x)
        mu, raw = sums[1], sums[2] + self._log_sigma_c
        sigma = self._sigma_of(sums[2])
        d = finite_vector("action", actions, self.learners) - mu
        clamped = (raw > self._log_sigma_max) | (np.exp(raw) < self.sigma_min)
        g_sigma = np.where(clamped, 0.0, d * d / (sigma * sigma) - 1.0)
        ids = np.asarray(x).reshape(self.learners, -1)
        count = np.array([np.bincount(row, minlength=self.num_features) for row in ids], dtype=float)
        return (d / (sigma * sigma))[:, None] * count, g_sigma[:, None] * count

    # -- learning -----------------------------------------------------------------------------------------

    def start(self, x: Any) -> None:
        """Begin a new episode in the state with features ``x`` (learners, m): traces cleared, no action."""
        self._begin(x)
        self._read_current()
        self._action = None
        self._delta[:] = 0.0

    def _read_current(self) -> None:
        self._set_current(self._traces.sums(self._p, self._m))

    def _set_current(self, sums: np.ndarray) -> None:
        self._value, self._mu = sums[0], sums[1]
        self._sigma = self._sigma_of(sums[2])
        self._sigma2 = self._sigma * self._sigma

    def act(self) -> np.ndarray:
        """Sample a_j ~ N(mu_j, sigma_j^2) in the current state and hold them for the next update.

        The samples are not bounded: the caller bounds what it sends to the joints, while the learner keeps
        the samples so that its compatible features stay unbiased.
        """
        if self._g is None:
            raise RuntimeError("call start(x) before act()")
        self._action = self._mu + self._sigma * self._noise.draw()
        return self._action.copy()

    def hold(self, actions: Any) -> None:
        """Hold given actions (e.g. ones another controller took) for the next update."""
        self._action = finite_vector("action", actions, self.learners)

    def update(self, rewards: Any, x_next: Any) -> np.ndarray:
        """One critic + actor step of every learner for the held actions, then move to ``x_next``.

        Returns the TD errors. The held actions persist: several updates may follow one :meth:`act`.
        """
        if self._g is None:
            raise RuntimeError("call start(x) before update()")
        if self._action is None:
            raise RuntimeError("call act() (or hold()) before update()")
        r = finite_vector("reward", rewards, self.learners)
        g_next, m_next = self._global(x_next)  # checked before anything changes
        s = self._traces
        g = self._grad  # row 0 stays 1: the critic's feature is x itself
        np.subtract(self._action, self._mu, out=g[1])  # a - mu
        np.multiply(g[1], g[1], out=g[2])
        g[2] -= self._sigma2  # (a - mu)^2 - sigma^2
        # e_v, e_mu, e_sigma <- gamma lambda e + (1, a - mu, (a - mu)^2 - sigma^2) x
        s.decay(self.gamma * self.lambda_)
        s.add_traces(self._p, g, self._m, self._chain)
        p_next, chain_next = self._advance(g_next)
        # weights (rows 0-2) and new traces (rows 3-5) summed over x': w . x' before the step, and what the
        # step adds to each weight sum, so the next state's mu and sigma need no second gather
        sums = s.both_sums(p_next, m_next)
        # delta = r + gamma w . x' - w . x   (w . x was computed at the end of the previous update)
        delta = r + self.gamma * sums[0] - self._value
        # w += step_v delta e_v,  u_mu += step_mu delta e_mu,  u_sigma += step_sigma delta e_sigma
        np.multiply(self._step_sizes(), delta, out=self._coef)
        scaled = s.step_weights(self._coef)
        self.updates += 1
        self._g, self._m, self._p = g_next, m_next, p_next
        self._chain = chain_next
        scaled *= sums[3:]
        scaled += sums[:3]
        self._set_current(scaled)
        self._delta = delta
        return delta.copy()

    def _step_sizes(self) -> np.ndarray:
        if self.step_decay is None:
            return self._steps
        a = self._steps_now
        a[0, 0], a[1, 0], a[2, 0] = self.step_sizes()
        return a

    def step(self, rewards: Any, x_next: Any) -> np.ndarray:
        """:meth:`update` then :meth:`act`: one pass of the algorithm's loop; returns the next actions."""
        self.update(rewards, x_next)
        return self.act()

    # -- read-outs ----------------------------------------------------------------------------------------

    mu = ArrayCopy("_mu", "Policy means in the current state.")
    sigma = ArrayCopy("_sigma", "Policy deviations in the current state (never below ``sigma_min``).")

    @property
    def action(self) -> np.ndarray | None:
        """The held actions, or None before the first :meth:`act` of an episode."""
        return None if self._action is None else self._action.copy()

    # -- persistence --------------------------------------------------------------------------------------

    def state_dict(self) -> dict:
        """The learned weights: ``w`` (critic), ``u_mu``, ``u_sigma``, each (learners, num_features).

        Traces are not part of the state: a restored learner starts a new episode.
        """
        full = self._weights()
        return {"w": full[0].copy(), "u_mu": full[1].copy(), "u_sigma": full[2].copy()}

    def member(self, index: int) -> ACRLGroup:
        """Block ``index`` of a batch (see the class) as a group of its own: its settings, its seed and a
        copy of its weights, as the run would have them alone (a fresh noise generator, no traces)."""
        if not isinstance(self.seed, list):
            raise ValueError("member() is for a batch built with one seed per block")
        if not 0 <= index < len(self.seed):
            raise IndexError(f"block {index} of {len(self.seed)}")
        rows = slice(index * self.block, (index + 1) * self.block)
        config = dict(self.config(), learners=self.block, seed=self.seed[index])
        return ACRLGroup.from_arrays(config, {k: v[rows] for k, v in self.state_dict().items()})

    @classmethod
    def from_arrays(
        cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray], seed: int | None = None
    ) -> ACRLGroup:
        """Rebuild from :meth:`config` and :meth:`state_dict` (``seed`` overrides the stored one)."""
        kwargs = lambda_renamed(config)
        if seed is not None:
            kwargs["seed"] = seed
        group = cls(**kwargs)
        group._load(arrays, ("w", "u_mu", "u_sigma"))
        return group
