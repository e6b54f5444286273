"""The continuous actor-critic with eligibility traces (ACRL) that the thesis uses, after Degris,
Pilarski & Sutton (2012), on sparse binary features.

:class:`ACRL` is one learner written as the algorithm box reads (Algorithm 2); :class:`ACRLGroup` runs
several independent learners (one per learned joint) in the same numpy calls, several times cheaper
than one by one, and the tests check it against :class:`ACRL` step by step. One step, for the held
action ``a`` taken in the state with features ``x`` and arriving in ``x'`` with reward ``r``::

    mu = u_mu . x,   sigma = max(exp(u_sigma . x + log sigma_c), sigma_min),   a ~ N(mu, sigma^2)
    delta = r + gamma w . x' - w . x
    e_v     = gamma lambda e_v     + x                         w       += alpha_v     delta e_v
    e_mu    = gamma lambda e_mu    + (a - mu) x                u_mu    += alpha_mu    delta e_mu
    e_sigma = gamma lambda e_sigma + ((a - mu)^2 - sigma^2) x  u_sigma += alpha_sigma delta e_sigma

The actor's features are the compatible features grad log pi scaled by sigma^2, which keeps the mean's
step bounded as sigma shrinks. Traces are accumulating and sparse: equal to dense traces except that
entries below ``trace_cutoff`` are zero (checked every ``cull_interval`` updates).

Optionally the step sizes shrink with the learner's own update count ``n`` (a :class:`StepDecay`): large
steps while the policy is far from the demonstration, small ones once its error sits on the floor the
subject's variation leaves, where a constant large step only adds jitter. Update ``n`` (0 for the first)
uses ``alpha * (f + (1 - f) tau / (tau + n))``: the full step at first, half of the way to the floor
fraction ``f`` after ``tau`` updates. The actor's two steps always follow it, the critic's optionally.
Because the schedule reads only the update count, a batch of seeds in lockstep and each seed alone still
take identical steps; the count is saved with the learner's settings, so a restored learner continues it.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.learning.group import (
    DEFAULT_CULL_INTERVAL,
    DEFAULT_SIGMA_MAX,
    DEFAULT_TRACE_CUTOFF,
    LearnerGroup,
    active_features,
    checked_interval,
    finite_scalar,
    finite_vector,
    lambda_renamed,
    positive,
    preset_section,
    unit_interval,
    weight_vector,
)
from acrl_lfd.learning.traces import DeferredTraces, SparseTraces

_LOG_2PI = math.log(2.0 * math.pi)
_REQUIRED = ("alpha_v", "alpha_mu", "alpha_sigma_over_alpha_mu", "gamma", "lambda", "sigma_c", "sigma_min")
#: The keys an ``acrl`` preset section may leave out (the preset schema takes them from here).
OPTIONAL_KEYS = ("sigma_max", "trace_cutoff", "trace_cull_interval", "step_decay_updates", "step_decay_floor",
                 "step_decay_critic")


# The settings a learner is rebuilt from (``from_arrays``), under the names its files use.
HYPERPARAMETERS = ("num_features", "alpha_v", "alpha_mu", "alpha_sigma", "gamma", "lambda", "sigma_c",
                   "sigma_min", "sigma_max", "trace_cutoff", "cull_interval", "repeats", "seed")


def hyperparameters(learner: Any) -> dict:
    """The :data:`HYPERPARAMETERS` of an ``ACRL`` or ``ACRLGroup`` (``lambda`` is ``lambda_`` in Python),
    and, when its step sizes decay, the schedule's settings and the update count so far (a learner without
    a schedule stores exactly what it stored before the option existed)."""
    out = {name: getattr(learner, "lambda_" if name == "lambda" else name) for name in HYPERPARAMETERS}
    decay = learner.step_decay
    if decay is not None:
        out.update(step_decay_updates=decay.tau, step_decay_floor=decay.floor, step_decay_critic=decay.critic,
                   updates=learner.updates)
    return out


class StepDecay:
    """The step-size schedule: update ``n`` (0 for the first) takes ``f + (1 - f) tau / (tau + n)`` of the
    preset's step sizes, for the actor always and for the critic if ``critic``.

    Args:
        tau: the update count at which the step is halfway from the full step to the floor (> 0).
        floor: the fraction ``f`` the step sizes approach, in [0, 1].
        critic: whether the critic's step size decays too (else only the actor's).
    """

    def __init__(self, tau: float, floor: float = 0.0, critic: bool = True) -> None:
        self.tau = positive("step_decay_updates", tau)
        self.floor = unit_interval("step_decay_floor", floor)
        if not isinstance(critic, (bool, np.bool_)):
            raise ValueError(f"step_decay_critic must be true or false, got {critic!r}")
        self.critic = bool(critic)

    def fraction(self, n: int) -> float:
        """The fraction of the full step sizes that update ``n`` (counted from 0) uses."""
        return self.floor + (1.0 - self.floor) * self.tau / (self.tau + n)

    def fractions(self, n: int) -> tuple[float, float]:
        """(critic's, actor's) fractions for update ``n``."""
        actor = self.fraction(n)
        return (actor if self.critic else 1.0), actor

    @classmethod
    def from_settings(cls, tau: float | None, floor: float, critic: bool) -> StepDecay | None:
        """The schedule of the constructor arguments, or None (constant step sizes) without ``tau``."""
        return None if tau is None else cls(tau, floor, critic)


def checked_updates(value: Any) -> int:
    """An update count as an int >= 0."""
    n = int(value)
    if n < 0 or n != value:
        raise ValueError(f"updates must be an integer >= 0, got {value!r}")
    return n


def batch_seeds(seed: Any, learners: int) -> int | list | None:
    """A group's ``seed``: None, one int, or a list of ints, one per equal block of the learners."""
    if seed is None or isinstance(seed, (int, np.integer)):
        return None if seed is None else int(seed)
    seeds = [int(s) for s in seed]
    if not seeds or learners % len(seeds):
        raise ValueError(f"{len(seeds)} seed(s) do not split {learners} learners into equal blocks")
    return seeds


def acrl_parameters(config: Mapping[str, Any], num_active: int) -> dict:
    """Constructor arguments from a preset's ``acrl`` mapping: its step sizes are numerators over m."""
    c = preset_section(config, "acrl", _REQUIRED, OPTIONAL_KEYS)
    m = int(num_active)
    alpha_mu = float(c["alpha_mu"]) / m
    return {
        "alpha_v": float(c["alpha_v"]) / m,
        "alpha_mu": alpha_mu,
        "alpha_sigma": float(c["alpha_sigma_over_alpha_mu"]) * alpha_mu,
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


class ACRL:
    """One continuous actor-critic learner: a critic ``w`` and a Gaussian policy ``u_mu``, ``u_sigma``.

    Args:
        num_features: length of each weight vector (``TileCoder.size``).
        alpha_v, alpha_mu, alpha_sigma: step sizes of the critic, the mean and the deviation.
        gamma: discount per update; lambda_: trace decay (critic and actor).
        sigma_c: the deviation of a fresh policy (sigma = exp(u_sigma . x + log sigma_c)).
        sigma_min: the floor on sigma; sigma_max: a ceiling that only guards exp() against overflow.
        trace_cutoff: traces below this are dropped, every ``cull_interval`` updates.
        step_decay_updates, step_decay_floor, step_decay_critic: the step-size schedule (:class:`StepDecay`:
            its ``tau`` in updates, ``floor`` and ``critic``); None (the default) keeps the steps constant.
        updates: updates already made (a restored learner's count, where its schedule continues).
        repeats: accepted for symmetry with :class:`ACRLGroup` (repeated indices are always handled here).
        seed: seed of the action noise (``np.random.default_rng``).
    """

    def __init__(
        self,
        num_features: int,
        alpha_v: float,
        alpha_mu: float,
        alpha_sigma: float,
        gamma: float,
        lambda_: float,
        sigma_c: float = 1.0,
        sigma_min: float = 0.01,
        sigma_max: float = DEFAULT_SIGMA_MAX,
        trace_cutoff: float = DEFAULT_TRACE_CUTOFF,
        cull_interval: int = DEFAULT_CULL_INTERVAL,
        step_decay_updates: float | None = None,
        step_decay_floor: float = 0.0,
        step_decay_critic: bool = True,
        updates: int = 0,
        repeats: bool = True,
        seed: int | None = None,
    ) -> None:
        self.num_features = int(num_features)
        if self.num_features < 1:
            raise ValueError("num_features must be >= 1")
        self.alpha_v = positive("alpha_v", alpha_v)
        self.alpha_mu = positive("alpha_mu", alpha_mu)
        self.alpha_sigma = positive("alpha_sigma", alpha_sigma)
        self.gamma = unit_interval("gamma", gamma)
        self.lambda_ = unit_interval("lambda", lambda_)
        self.sigma_c = positive("sigma_c", sigma_c)
        self.sigma_min = positive("sigma_min", sigma_min)
        self.sigma_max = positive("sigma_max", sigma_max)
        if self.sigma_max <= self.sigma_min:
            raise ValueError("sigma_max must be above sigma_min")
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
        self.step_decay = StepDecay.from_settings(step_decay_updates, step_decay_floor, step_decay_critic)
        self.updates = checked_updates(updates)  # made so far (the schedule's n), restored ones included
        self._updates = 0  # since construction: traces are culled every cull_interval of them
        self.value = 0.0  # w . x of the current state
        self.td_error = 0.0  # delta of the last update
        self.mu, self.sigma = 0.0, self.sigma_c  # the policy in the current state

    @classmethod
    def from_config(
        cls,
        config: Mapping[str, Any],
        num_features: int,
        num_active: int,
        seed: int | None = None,
        repeats: bool = True,
    ) -> ACRL:
        """Build from a preset's ``acrl`` mapping; its step sizes are numerators over ``num_active``."""
        return cls(num_features, **acrl_parameters(config, num_active), repeats=repeats, seed=seed)

    @classmethod
    def for_coder(cls, config: Mapping[str, Any], coder: Any, seed: int | None = None) -> ACRL:
        """Build for a :class:`~acrl_lfd.learning.tiles.TileCoder` (its size, m, and whether it hashes)."""
        return cls.from_config(config, coder.size, coder.num_active, seed, coder.memory_size is not None)

    def config(self) -> dict:
        """Hyperparameters (step sizes as used) as a JSON-compatible mapping, for :meth:`from_arrays`."""
        return hyperparameters(self)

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
        return -0.5 * z * z - math.log(sigma) - 0.5 * _LOG_2PI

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
        # w += alpha_v delta e_v;  u_mu += alpha_mu delta e_mu;  u_sigma += alpha_sigma delta e_sigma
        alpha_v, alpha_mu, alpha_sigma = self.step_sizes()
        traced, (e_v, e_mu, e_sigma) = self.traces.ids, self.traces.values
        self.w[traced] += alpha_v * delta * e_v
        self.u_mu[traced] += alpha_mu * delta * e_mu
        self.u_sigma[traced] += alpha_sigma * delta * e_sigma
        self.updates += 1
        self._x = x_next.copy()
        self._look_at(self._x)
        self.td_error = delta
        return delta

    def step_sizes(self) -> tuple[float, float, float]:
        """(alpha_v, alpha_mu, alpha_sigma) that the next update uses (the schedule's, if there is one)."""
        if self.step_decay is None:
            return self.alpha_v, self.alpha_mu, self.alpha_sigma
        critic, actor = self.step_decay.fractions(self.updates)
        return self.alpha_v * critic, self.alpha_mu * actor, self.alpha_sigma * actor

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


class ACRLGroup(LearnerGroup):
    """Independent continuous actor-critic learners (one per learned joint), updated together.

    The learners can also be a batch of independent runs that share their settings (the seeds of one
    parameter study, each with the learned joints): with a sequence of ``seeds``, the learners are split
    into that many equal blocks, in order, and each block draws its action noise from its own generator,
    exactly as a group of one block's learners with that seed does, so that every run's result is the
    one it has alone. :meth:`member` gives one block as a group of its own.

    Args:
        learners: how many learners (each with its own critic, policy, traces).
        num_features: length of each weight vector (``TileCoder.size``).
        alpha_v, alpha_mu, alpha_sigma: step sizes of the critic, the mean and the deviation.
        gamma: discount per update; lambda_: trace decay (critic and actor).
        sigma_c: the deviation of a fresh policy (sigma = exp(u_sigma . x + log sigma_c)).
        sigma_min: the floor on sigma; sigma_max: a ceiling that only guards exp() against overflow.
        trace_cutoff: traces below this are dropped, every ``cull_interval`` updates.
        step_decay_updates, step_decay_floor, step_decay_critic: the step-size schedule (:class:`StepDecay`:
            its ``tau`` in updates, ``floor`` and ``critic``); None (the default) keeps the steps constant.
        updates: updates already made (a restored learner's count, where its schedule continues).
        repeats: whether feature vectors can repeat an index (hashed tile coders).
        seed: seed of the action noise (``np.random.default_rng``), or one seed per block of a batch.
    """

    ROWS = 3  # critic w, mean u_mu, deviation u_sigma; with the traces e_v, e_mu, e_sigma
    TRACES = DeferredTraces

    def __init__(
        self,
        learners: int,
        num_features: int,
        alpha_v: float,
        alpha_mu: float,
        alpha_sigma: float,
        gamma: float,
        lambda_: float,
        sigma_c: float = 1.0,
        sigma_min: float = 0.01,
        sigma_max: float = DEFAULT_SIGMA_MAX,
        trace_cutoff: float = DEFAULT_TRACE_CUTOFF,
        cull_interval: int = DEFAULT_CULL_INTERVAL,
        step_decay_updates: float | None = None,
        step_decay_floor: float = 0.0,
        step_decay_critic: bool = True,
        updates: int = 0,
        repeats: bool = True,
        seed: int | Sequence[int] | None = None,
    ) -> None:
        super().__init__(learners, num_features, trace_cutoff, cull_interval, repeats)
        self.alpha_v = positive("alpha_v", alpha_v)
        self.alpha_mu = positive("alpha_mu", alpha_mu)
        self.alpha_sigma = positive("alpha_sigma", alpha_sigma)
        self.gamma = unit_interval("gamma", gamma)
        self.lambda_ = unit_interval("lambda", lambda_)
        self.sigma_c = positive("sigma_c", sigma_c)
        self.sigma_min = positive("sigma_min", sigma_min)
        self.sigma_max = positive("sigma_max", sigma_max)
        if self.sigma_max <= self.sigma_min:
            raise ValueError("sigma_max must be above sigma_min")
        self.seed = batch_seeds(seed, self.learners)
        self.step_decay = StepDecay.from_settings(step_decay_updates, step_decay_floor, step_decay_critic)
        self.updates = checked_updates(updates)  # made so far (the schedule's n), restored ones included
        self._log_sigma_c = math.log(self.sigma_c)
        self._log_sigma_max = math.log(self.sigma_max)
        if isinstance(self.seed, list):
            self._rngs = [np.random.default_rng(s) for s in self.seed]
            self.block = self.learners // len(self.seed)
            self._noise = np.zeros(self.learners)
            k = self.block
            self._noise_blocks = [self._noise[b * k : (b + 1) * k] for b in range(len(self.seed))]
        else:
            self._rng = np.random.default_rng(self.seed)
            self.block = self.learners
        self._alphas = np.array([[self.alpha_v], [self.alpha_mu], [self.alpha_sigma]])
        self._alphas_now = self._alphas.copy()  # this update's, with a schedule
        self._coef = np.zeros((3, self.learners))
        self._grad = np.ones((3, self.learners))
        n = self.learners
        self._mu, self._sigma = np.zeros(n), np.full(n, self.sigma_c)
        self._sigma2 = self._sigma * self._sigma
        self._action: np.ndarray | None = None

    @classmethod
    def from_config(
        cls,
        config: Mapping[str, Any],
        learners: int,
        num_features: int,
        num_active: int,
        seed: int | None = None,
        repeats: bool = True,
    ) -> ACRLGroup:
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
        """Hyperparameters (step sizes as used) as a JSON-compatible mapping, for :meth:`from_arrays`."""
        return {"learners": self.learners, **hyperparameters(self)}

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
        return -0.5 * z * z - np.log(sigma) - 0.5 * _LOG_2PI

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
        if isinstance(self.seed, list):
            for rng, noise in zip(self._rngs, self._noise_blocks):
                rng.standard_normal(out=noise)
            self._action = self._mu + self._sigma * self._noise
        else:
            self._action = self._mu + self._sigma * self._rng.standard_normal(self.learners)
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
        # w += alpha_v delta e_v,  u_mu += alpha_mu delta e_mu,  u_sigma += alpha_sigma delta e_sigma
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
            return self._alphas
        critic, actor = self.step_decay.fractions(self.updates)
        a = self._alphas_now
        a[0, 0], a[1, 0], a[2, 0] = self.alpha_v * critic, self.alpha_mu * actor, self.alpha_sigma * actor
        return a

    def step_sizes(self) -> tuple[float, float, float]:
        """(alpha_v, alpha_mu, alpha_sigma) that the next update uses (the schedule's, if there is one)."""
        return tuple(float(a) for a in self._step_sizes()[:, 0].copy())

    def step(self, rewards: Any, x_next: Any) -> np.ndarray:
        """:meth:`update` then :meth:`act`: one pass of the algorithm's loop; returns the next actions."""
        self.update(rewards, x_next)
        return self.act()

    # -- read-outs ----------------------------------------------------------------------------------------

    @property
    def mu(self) -> np.ndarray:
        """Policy means in the current state."""
        return self._mu.copy()

    @property
    def sigma(self) -> np.ndarray:
        """Policy standard deviations in the current state (never below ``sigma_min``)."""
        return self._sigma.copy()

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


