"""The continuous actor-critic with eligibility traces (ACRL) that the thesis uses, after Degris,
Pilarski & Sutton (2012), on sparse binary features.

Two forms of one learner share what this module defines (the settings, their checks and the step sizes an
update uses): :class:`ACRL` is one learner written as the algorithm box reads (Algorithm 2), kept as the
reference that the tests check the fast form against step by step;
:class:`~acrl_lfd.learning.acrl_group.ACRLGroup` runs several independent learners (one per learned joint,
or a batch of seeds) in the same numpy calls, several times cheaper than one by one, and is what training,
the online learner and deployment use. One step, for the held action ``a`` taken in the state with
features ``x`` and arriving in ``x'`` with reward ``r``::

    mu = u_mu . x,   sigma = max(exp(u_sigma . x + log sigma_c), sigma_min),   a ~ N(mu, sigma^2)
    delta = r + gamma w . x' - w . x
    e_v     = gamma lambda e_v     + x                         w       += step_v     delta e_v
    e_mu    = gamma lambda e_mu    + (a - mu) x                u_mu    += step_mu    delta e_mu
    e_sigma = gamma lambda e_sigma + ((a - mu)^2 - sigma^2) x  u_sigma += step_sigma delta e_sigma

The step sizes ``step_*`` are the thesis's alpha divided by the number of active features m: a preset
writes the numerators (``alpha_v``, ``alpha_mu``, as the thesis does) and :func:`acrl_parameters` divides
them, so that one name never stands for both quantities. The actor's features are the compatible features
grad log pi scaled by sigma^2, which keeps the mean's step bounded as sigma shrinks. Traces are
accumulating and sparse: equal to dense traces except that entries below ``trace_cutoff`` are zero
(checked every ``cull_interval`` updates). Optionally the step sizes shrink with the learner's own update
count (:class:`~acrl_lfd.learning.step_decay.StepDecay`).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from acrl_lfd.learning.group import (
    DEFAULT_CULL_INTERVAL,
    DEFAULT_SIGMA_MAX,
    DEFAULT_TRACE_CUTOFF,
    active_features,
    checked_interval,
    finite_scalar,
    lambda_renamed,
    positive,
    preset_section,
    unit_interval,
    weight_vector,
)
from acrl_lfd.learning.step_decay import StepDecay, checked_updates
from acrl_lfd.learning.traces import SparseTraces

LOG_2PI = math.log(2.0 * math.pi)
_REQUIRED = ("alpha_v", "alpha_mu", "alpha_sigma_over_alpha_mu", "gamma", "lambda", "sigma_c", "sigma_min")
#: The keys an ``acrl`` preset section may leave out (the preset schema takes them from here).
OPTIONAL_KEYS = ("sigma_max", "trace_cutoff", "trace_cull_interval", "step_decay_updates", "step_decay_floor",
                 "step_decay_critic")

# The settings a learner is rebuilt from (``from_arrays``), under the names its files use.
HYPERPARAMETERS = ("num_features", "step_v", "step_mu", "step_sigma", "gamma", "lambda", "sigma_c",
                   "sigma_min", "sigma_max", "trace_cutoff", "cull_interval", "repeats", "seed")


def acrl_parameters(config: Mapping[str, Any], num_active: int) -> dict:
    """Constructor arguments from a preset's ``acrl`` mapping: its step sizes are numerators over m."""
    c = preset_section(config, "acrl", _REQUIRED, OPTIONAL_KEYS)
    m = int(num_active)
    step_mu = float(c["alpha_mu"]) / m
    return {
        "step_v": float(c["alpha_v"]) / m,
        "step_mu": step_mu,
        "step_sigma": float(c["alpha_sigma_over_alpha_mu"]) * step_mu,
        "gamma": c["gamma"],
        "lambda_": c["lambda"],
        "sigma_c": c["sigma_c"],
        "sigma_min": c["sigma_min"],
        "sigma_max": c.get("sigma_max", DEFAULT_SIGMA_MAX),
        "trace_cutoff": c.get("trace_cutoff", DEFAULT_TRACE_CUTOFF),
        "cull_interval": c.get("trace_cull_interval", DEFAULT_CULL_INTERVAL),
        "step_decay_updates": c.get("step_decay_updates"),
        "step_decay_floor": c.get("step_decay_floor", 0.0),
        "step_decay_critic": c.get("step_decay_critic", True),
    }


class ACRLSettings:
    """The settings both forms of the learner hold beside their weights, checked in one place.

    The constructors of :class:`ACRL` and :class:`~acrl_lfd.learning.acrl_group.ACRLGroup` take them:

    Args:
        step_v, step_mu, step_sigma: step sizes of the critic, the mean and the deviation, as an update uses
            them (a preset's numerators over m; :func:`acrl_parameters`).
        gamma: discount per update; lambda_: trace decay (critic and actor).
        sigma_c: the deviation of a fresh policy (sigma = exp(u_sigma . x + log sigma_c)).
        sigma_min: the floor on sigma; sigma_max: a ceiling that only guards exp() against overflow.
        trace_cutoff: traces below this are dropped, every ``cull_interval`` updates.
        step_decay_updates, step_decay_floor, step_decay_critic: the step-size schedule (:class:`StepDecay`:
            its ``tau`` in updates, ``floor`` and ``critic``); None (the default) keeps the steps constant.
        updates: updates already made (a restored learner's count, where its schedule continues).
        repeats: whether feature vectors can repeat an index (hashed tile coders).
        seed: seed of the action noise (``np.random.default_rng``).
    """

    num_features: int
    trace_cutoff: float
    cull_interval: int
    repeats: bool
    seed: Any

    def _settle(
        self,
        step_v: float,
        step_mu: float,
        step_sigma: float,
        gamma: float,
        lambda_: float,
        sigma_c: float = 1.0,
        sigma_min: float = 0.01,
        sigma_max: float = DEFAULT_SIGMA_MAX,
        step_decay_updates: float | None = None,
        step_decay_floor: float = 0.0,
        step_decay_critic: bool = True,
        updates: int = 0,
    ) -> None:
        self.step_v = positive("step_v", step_v)
        self.step_mu = positive("step_mu", step_mu)
        self.step_sigma = positive("step_sigma", step_sigma)
        self.gamma = unit_interval("gamma", gamma)
        self.lambda_ = unit_interval("lambda", lambda_)
        self.sigma_c = positive("sigma_c", sigma_c)
        self.sigma_min = positive("sigma_min", sigma_min)
        self.sigma_max = positive("sigma_max", sigma_max)
        if self.sigma_max <= self.sigma_min:
            raise ValueError("sigma_max must be above sigma_min")
        self.step_decay = StepDecay.from_settings(step_decay_updates, step_decay_floor, step_decay_critic)
        self.updates = checked_updates(updates)  # made so far (the schedule's n), restored ones included

    def config(self) -> dict:
        """The settings (step sizes as used) as a JSON-compatible mapping, for ``from_arrays``: the
        :data:`HYPERPARAMETERS` (``lambda`` is ``lambda_`` in Python) and, when the step sizes decay, the
        schedule's settings and the update count so far (a learner without a schedule stores exactly what
        it stored before the option existed)."""
        out = {name: getattr(self, "lambda_" if name == "lambda" else name) for name in HYPERPARAMETERS}
        decay = self.step_decay
        if decay is not None:
            out.update(step_decay_updates=decay.tau, step_decay_floor=decay.floor,
                       step_decay_critic=decay.critic, updates=self.updates)
        return out

    def step_sizes(self) -> tuple[float, float, float]:
        """(step_v, step_mu, step_sigma) that the next update uses (the schedule's, if there is one)."""
        if self.step_decay is None:
            return self.step_v, self.step_mu, self.step_sigma
        critic, actor = self.step_decay.fractions(self.updates)
        return self.step_v * critic, self.step_mu * actor, self.step_sigma * actor


class ACRL(ACRLSettings):
    """One continuous actor-critic learner: a critic ``w`` and a Gaussian policy ``u_mu``, ``u_sigma``.

    The reference form, kept on purpose beside the fast group: dense weight vectors and plain sparse
    traces, one line of code per line of the algorithm, so that the group's bookkeeping is checked against
    something that can be read.

    Args:
        num_features: length of each weight vector (``TileCoder.size``).
        the others: see :class:`ACRLSettings` (``repeats`` is accepted for symmetry with the group: repeated
            indices are always handled here).
    """

    def __init__(
        self, num_features: int, step_v: float, step_mu: float, step_sigma: float, gamma: float,
        lambda_: float, trace_cutoff: float = DEFAULT_TRACE_CUTOFF,
        cull_interval: int = DEFAULT_CULL_INTERVAL, repeats: bool = True, seed: int | None = None,
        **settings: Any,
    ) -> None:
        self.num_features = int(num_features)
        if self.num_features < 1:
            raise ValueError("num_features must be >= 1")
        self._settle(step_v, step_mu, step_sigma, gamma, lambda_, **settings)
        self.trace_cutoff = positive("trace_cutoff", trace_cutoff)
        self.cull_interval = checked_interval(cull_interval)
        self.repeats = bool(repeats)
        self.seed = None if seed is None else int(seed)
        self._rng = np.random.default_rng(self.seed)
        self.w = np.zeros(self.num_features)  # critic
        self.u_mu = np.zeros(self.num_features)  # policy mean
        self.u_sigma = np.zeros(self.num_features)  # policy log deviation (around log sigma_c)
        self.traces = SparseTraces(3, self.num_features, self.trace_cutoff)  # e_v, e_mu, e_sigma
        self._x: np.ndarray | None = None
        self._action: float | None = None
        self._updates = 0  # since construction: traces are culled every cull_interval of them
        self.value = 0.0  # w . x of the current state
        self.td_error = 0.0  # delta of the last update
        self.mu, self.sigma = 0.0, self.sigma_c  # the policy in the current state

    @classmethod
    def from_config(cls, config: Mapping[str, Any], num_features: int, num_active: int,
                    seed: int | None = None, repeats: bool = True) -> ACRL:
        """Build from a preset's ``acrl`` mapping; its step sizes are numerators over ``num_active``."""
        return cls(num_features, **acrl_parameters(config, num_active), repeats=repeats, seed=seed)

    @classmethod
    def for_coder(cls, config: Mapping[str, Any], coder: Any, seed: int | None = None) -> ACRL:
        """Build for a :class:`~acrl_lfd.learning.tiles.TileCoder` (its size, m, and whether it hashes)."""
        return cls.from_config(config, coder.size, coder.num_active, seed, coder.memory_size is not None)

    # -- the policy ---------------------------------------------------------------------------------------

    def policy(self, x: Any) -> tuple[float, float]:
        """(mu, sigma) of the policy at features ``x``, without learning."""
        x = active_features(x, self.num_features)
        return float(self.u_mu[x].sum()), self._sigma_of(float(self.u_sigma[x].sum()))

    def _sigma_of(self, u_sigma_x: float) -> float:
        log_sigma = min(u_sigma_x + math.log(self.sigma_c), math.log(self.sigma_max))
        return max(math.exp(log_sigma), self.sigma_min)

    def predict(self, x: Any) -> float:
        """The critic's value estimate w . x of any features, no learning."""
        return float(self.w[active_features(x, self.num_features)].sum())

    def mean_action(self, x: Any = None) -> float:
        """The policy mean at ``x`` (default: the current state): the deterministic deployed action."""
        return self.mu if x is None else self.policy(x)[0]

    def log_prob(self, action: float, x: Any) -> float:
        """log pi(action | x) of the Gaussian policy."""
        mu, sigma = self.policy(x)
        z = (finite_scalar("action", action) - mu) / sigma
        return -0.5 * z * z - math.log(sigma) - 0.5 * LOG_2PI

    def grad_log_pi(self, action: float, x: Any) -> tuple[np.ndarray, np.ndarray]:
        """Dense gradients of log pi(action | x) with respect to u_mu and u_sigma.

        ``(a - mu) / sigma^2 x`` and ``((a - mu)^2 / sigma^2 - 1) x``, the latter zero where sigma sits on its
        floor or ceiling. The learner's actor features are these times sigma^2.
        """
        x = active_features(x, self.num_features)
        mu, sigma = self.policy(x)
        d = finite_scalar("action", action) - mu
        raw = float(self.u_sigma[x].sum()) + math.log(self.sigma_c)
        clamped = raw > math.log(self.sigma_max) or math.exp(raw) < self.sigma_min
        counts = np.bincount(x, minlength=self.num_features).astype(float)
        g_sigma = 0.0 if clamped else d * d / (sigma * sigma) - 1.0
        return d / (sigma * sigma) * counts, g_sigma * counts

    # -- learning -----------------------------------------------------------------------------------------

    def start(self, x: Any) -> None:
        """Begin a new episode in the state with features ``x``: traces cleared, no action held."""
        self._x = active_features(x, self.num_features).copy()
        self.traces.clear()
        self._action = None
        self.td_error = 0.0
        self._look_at(self._x)

    def _look_at(self, x: np.ndarray) -> None:
        """The critic's value and the policy in the state ``x``."""
        self.value = float(self.w[x].sum())
        self.mu, self.sigma = float(self.u_mu[x].sum()), self._sigma_of(float(self.u_sigma[x].sum()))

    def act(self) -> float:
        """Sample a ~ N(mu, sigma^2) in the current state and hold it for the next update.

        The sample is not bounded: the caller bounds what it sends to the joint, while the learner keeps
        the sample so that its compatible features stay unbiased.
        """
        if self._x is None:
            raise RuntimeError("call start(x) before act()")
        self._action = self.mu + self.sigma * float(self._rng.standard_normal())
        return self._action

    def hold(self, action: float) -> None:
        """Hold a given action (e.g. one another controller took) for the next update."""
        self._action = finite_scalar("action", action)

    def update(self, reward: float, x_next: Any) -> float:
        """One critic + actor step for the held action, then move to ``x_next``; returns the TD error.

        The held action persists: several updates may follow one :meth:`act`.
        """
        if self._x is None:
            raise RuntimeError("call start(x) before update()")
        if self._action is None:
            raise RuntimeError("call act() (or hold()) before update()")
        r = finite_scalar("reward", reward)
        x, x_next = self._x, active_features(x_next, self.num_features)  # checked before anything changes
        a, mu, sigma = self._action, self.mu, self.sigma
        delta = r + self.gamma * float(self.w[x_next].sum()) - self.value
        # e_v <- gamma lambda e_v + x;  e_mu <- ... + (a - mu) x;  e_sigma <- ... + ((a - mu)^2 - sigma^2) x
        self.traces.decay(self.gamma * self.lambda_)
        self.traces.add(x, np.array([1.0, a - mu, (a - mu) ** 2 - sigma**2]))
        self._updates += 1
        if self._updates % self.cull_interval == 0:
            self.traces.cull()
        # w += step_v delta e_v;  u_mu += step_mu delta e_mu;  u_sigma += step_sigma delta e_sigma
        step_v, step_mu, step_sigma = self.step_sizes()
        traced, (e_v, e_mu, e_sigma) = self.traces.ids, self.traces.values
        self.w[traced] += step_v * delta * e_v
        self.u_mu[traced] += step_mu * delta * e_mu
        self.u_sigma[traced] += step_sigma * delta * e_sigma
        self.updates += 1
        self._x = x_next.copy()
        self._look_at(self._x)
        self.td_error = delta
        return delta

    def step(self, reward: float, x_next: Any) -> float:
        """:meth:`update` then :meth:`act`: one pass of the algorithm's loop; returns the next action."""
        self.update(reward, x_next)
        return self.act()

    @property
    def action(self) -> float | None:
        """The held action, or None before the first :meth:`act` of an episode."""
        return self._action

    @property
    def num_traced(self) -> int:
        """How many features carry a trace."""
        return self.traces.size

    # -- persistence --------------------------------------------------------------------------------------

    def state_dict(self) -> dict:
        """The learned weights ``w``, ``u_mu``, ``u_sigma``; traces are not part of the state."""
        return {"w": self.w.copy(), "u_mu": self.u_mu.copy(), "u_sigma": self.u_sigma.copy()}

    @classmethod
    def from_arrays(
        cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray], seed: int | None = None
    ) -> ACRL:
        """Rebuild from :meth:`config` and :meth:`state_dict` (``seed`` overrides the stored one)."""
        kwargs = lambda_renamed(config)
        kwargs.pop("learners", None)
        if seed is not None:
            kwargs["seed"] = seed
        learner = cls(**kwargs)
        for key in ("w", "u_mu", "u_sigma"):
            getattr(learner, key)[:] = weight_vector(arrays, key, learner.num_features)
        return learner


