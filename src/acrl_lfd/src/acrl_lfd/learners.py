"""TD(lambda) and the continuous actor-critic (ACRL) on sparse binary features.

Features are given as arrays of active indices (from :class:`acrl_lfd.tiles.TileCoder`); a repeated index
(a hash collision) is a feature of value 2. Traces are accumulating and kept on an active set
(:class:`acrl_lfd.traces.ActiveSet`): equal to dense traces except that entries below ``trace_cutoff`` are
zero. Step sizes are passed as they are used; ``from_config`` divides a preset's numerators by the number of
active features ``m``, so that one update moves a prediction by about ``alpha * delta``.

The ACRL step, for one learned joint (Degris, Pilarski & Sutton 2012; the thesis's Algorithm 2)::

    mu = u_mu . x,   sigma = max(exp(u_sigma . x + log sigma_c), sigma_min),   a ~ N(mu, sigma^2)
    delta = r + gamma w . x' - w . x
    e_v     = gamma lambda e_v     + x                         w       += alpha_v     delta e_v
    e_mu    = gamma lambda e_mu    + (a - mu) x                u_mu    += alpha_mu    delta e_mu
    e_sigma = gamma lambda e_sigma + ((a - mu)^2 - sigma^2) x  u_sigma += alpha_sigma delta e_sigma

The actor's features are the compatible features grad log pi scaled by sigma^2, which keeps the mean's step
bounded as sigma shrinks.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from acrl_lfd.traces import ActiveSet

_LOG_2PI = math.log(2.0 * math.pi)


def _features(x: Any, size: int) -> np.ndarray:
    ids = np.asarray(x)
    if ids.ndim != 1 or ids.size == 0 or ids.dtype.kind not in "iu":
        raise ValueError("features must be a non-empty 1-D integer array of active indices")
    if ids.min() < 0 or ids.max() >= size:
        raise ValueError(f"feature index out of range [0, {size})")
    return ids.astype(np.intp, copy=False)


def _finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _positive(name: str, value: float) -> float:
    v = float(value)
    if not v > 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def _unit(name: str, value: float) -> float:
    v = float(value)
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    return v


class TDLambda:
    """Linear TD(lambda) with accumulating traces, or true online TD(lambda) (dutch traces).

    Args:
        num_features: length of the weight vector (``TileCoder.size``).
        alpha: step size (already divided by the number of active features).
        gamma: discount per step.
        lambda_: trace decay.
        trace_cutoff: traces below this are dropped.
        true_online: use van Seijen & Sutton's true online TD(lambda).
    """

    def __init__(
        self,
        num_features: int,
        alpha: float,
        gamma: float,
        lambda_: float,
        trace_cutoff: float = 1e-8,
        true_online: bool = False,
    ) -> None:
        self.num_features = int(num_features)
        self.alpha = _positive("alpha", alpha)
        self.gamma = _unit("gamma", gamma)
        self.lambda_ = _unit("lambda", lambda_)
        self.trace_cutoff = _positive("trace_cutoff", trace_cutoff)
        self.true_online = bool(true_online)
        self._weights = np.zeros((1, self.num_features))
        self._set = ActiveSet(self._weights, 1, self.trace_cutoff)
        self._one = np.ones(1)
        self._x: np.ndarray | None = None
        self._dup = False
        self._value = 0.0
        self._v_old = 0.0
        self._delta = 0.0

    @classmethod
    def from_config(cls, config: Mapping[str, Any], num_features: int, num_active: int) -> TDLambda:
        """Build from a preset's ``td`` mapping: ``alpha`` there is the numerator of ``alpha / m``."""
        return cls(
            num_features=num_features,
            alpha=float(config["alpha"]) / int(num_active),
            gamma=config["gamma"],
            lambda_=config["lambda"],
            trace_cutoff=config["trace_cutoff"],
            true_online=config.get("true_online", False),
        )

    def config(self) -> dict:
        """Hyperparameters as a JSON-compatible mapping (for :meth:`from_arrays`)."""
        return {
            "num_features": self.num_features,
            "alpha": self.alpha,
            "gamma": self.gamma,
            "lambda": self.lambda_,
            "trace_cutoff": self.trace_cutoff,
            "true_online": self.true_online,
        }

    def start(self, x: Any) -> None:
        """Begin a new episode in the state with features ``x``: traces are cleared."""
        ids = _features(x, self.num_features)
        self._set.clear()
        p = self._set.insert(ids)
        self._x, self._dup = ids, self._set.has_duplicates(p)
        self._value = float(self._set.w[0, p].sum())
        self._v_old = 0.0
        self._delta = 0.0

    def update(self, cumulant: float, x_next: Any) -> float:
        """One TD(lambda) step from the current state to ``x_next``; returns the TD error delta."""
        if self._x is None:
            raise RuntimeError("call start(x) before update()")
        c = _finite("cumulant", cumulant)
        ids_next = _features(x_next, self.num_features)
        s, beta = self._set, self.gamma * self.lambda_
        p = s.pos[self._x]
        if self.true_online:
            ex = float(s.e[0, p].sum())
            s.decay(beta)
            self._one[0] = 1.0 - self.alpha * beta * ex
        else:
            s.decay(beta)
            self._one[0] = 1.0
        s.add(p, self._one, self._dup)
        s.cull()
        p = s.pos[self._x]
        p_next = s.insert(ids_next)
        v = float(s.w[0, p].sum())
        v_next = float(s.w[0, p_next].sum())
        delta = c + self.gamma * v_next - v
        if self.true_online:
            self._one[0] = self.alpha * (delta + v - self._v_old)
            s.step_weights(self._one)
            self._one[0] = -self.alpha * (v - self._v_old)
            if self._dup:
                unique, counts = np.unique(p, return_counts=True)
                s.w[0, unique] += self._one[0] * counts
            else:
                s.w[0, p] += self._one[0]
            self._v_old = v_next
        else:
            self._one[0] = self.alpha * delta
            s.step_weights(self._one)
        self._x, self._dup = ids_next, s.has_duplicates(p_next)
        self._value = float(s.w[0, p_next].sum())
        self._delta = delta
        return delta

    def predict(self, x: Any) -> float:
        """The value estimate w . x of any features (no learning)."""
        return float(self._set.read(_features(x, self.num_features))[0].sum())

    @property
    def value(self) -> float:
        """The value estimate of the current state, after the last update."""
        return self._value

    @property
    def td_error(self) -> float:
        """The TD error of the last update."""
        return self._delta

    @property
    def num_traced(self) -> int:
        """How many features currently carry a trace."""
        return self._set.size

    def state_dict(self) -> dict:
        """The learned weights as plain arrays: ``{"w": (num_features,)}``."""
        self._set.sync()
        return {"w": self._weights[0].copy()}

    @classmethod
    def from_arrays(cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> TDLambda:
        """Rebuild from :meth:`config` and :meth:`state_dict`; call :meth:`start` before updating."""
        td = cls(
            num_features=config["num_features"],
            alpha=config["alpha"],
            gamma=config["gamma"],
            lambda_=config["lambda"],
            trace_cutoff=config["trace_cutoff"],
            true_online=config.get("true_online", False),
        )
        w = np.asarray(arrays["w"], dtype=float)
        if w.shape != (td.num_features,):
            raise ValueError(f"weights have shape {w.shape}, expected ({td.num_features},)")
        td._weights[0] = w
        return td


class ACRL:
    """Continuous actor-critic with a Gaussian policy, for one learned joint.

    Args:
        num_features: length of each weight vector (``TileCoder.size``).
        alpha_v, alpha_mu, alpha_sigma: step sizes of the critic, the mean and the deviation.
        gamma: discount per update; lambda_: trace decay (critic and actor).
        sigma_c: the deviation of a fresh policy (sigma = exp(u_sigma . x + log sigma_c)).
        sigma_min: the floor on sigma; sigma_max: a ceiling that only guards against overflow.
        trace_cutoff: traces below this are dropped.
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
        sigma_max: float = 1e3,
        trace_cutoff: float = 1e-8,
        seed: int | None = None,
    ) -> None:
        self.num_features = int(num_features)
        self.alpha_v = _positive("alpha_v", alpha_v)
        self.alpha_mu = _positive("alpha_mu", alpha_mu)
        self.alpha_sigma = _positive("alpha_sigma", alpha_sigma)
        self.gamma = _unit("gamma", gamma)
        self.lambda_ = _unit("lambda", lambda_)
        self.sigma_c = _positive("sigma_c", sigma_c)
        self.sigma_min = _positive("sigma_min", sigma_min)
        self.sigma_max = _positive("sigma_max", sigma_max)
        if self.sigma_max <= self.sigma_min:
            raise ValueError("sigma_max must be above sigma_min")
        self.trace_cutoff = _positive("trace_cutoff", trace_cutoff)
        self.seed = seed
        self._log_sigma_c = math.log(self.sigma_c)
        self._log_sigma_max = math.log(self.sigma_max)
        self._rng = np.random.default_rng(seed)
        # Rows: critic w, mean u_mu, deviation u_sigma; the traces e_v, e_mu, e_sigma pair with them.
        self._weights = np.zeros((3, self.num_features))
        self._set = ActiveSet(self._weights, 3, self.trace_cutoff)
        self._alphas = np.array([self.alpha_v, self.alpha_mu, self.alpha_sigma])
        self._coef = np.zeros(3)
        self._grad = np.ones(3)
        self._x: np.ndarray | None = None
        self._dup = False
        self._value = 0.0
        self._mu = 0.0
        self._sigma = self.sigma_c
        self._action: float | None = None
        self._delta = 0.0

    @classmethod
    def from_config(
        cls, config: Mapping[str, Any], num_features: int, num_active: int, seed: int | None = None
    ) -> ACRL:
        """Build from a preset's ``acrl`` mapping; its step sizes are numerators over ``num_active``."""
        m = int(num_active)
        alpha_mu = float(config["alpha_mu"]) / m
        return cls(
            num_features=num_features,
            alpha_v=float(config["alpha_v"]) / m,
            alpha_mu=alpha_mu,
            alpha_sigma=float(config["alpha_sigma_over_alpha_mu"]) * alpha_mu,
            gamma=config["gamma"],
            lambda_=config["lambda"],
            sigma_c=config["sigma_c"],
            sigma_min=config["sigma_min"],
            sigma_max=config["sigma_max"],
            trace_cutoff=config["trace_cutoff"],
            seed=seed,
        )

    def config(self) -> dict:
        """Hyperparameters (step sizes as used) as a JSON-compatible mapping, for :meth:`from_arrays`."""
        return {
            "num_features": self.num_features,
            "alpha_v": self.alpha_v,
            "alpha_mu": self.alpha_mu,
            "alpha_sigma": self.alpha_sigma,
            "gamma": self.gamma,
            "lambda": self.lambda_,
            "sigma_c": self.sigma_c,
            "sigma_min": self.sigma_min,
            "sigma_max": self.sigma_max,
            "trace_cutoff": self.trace_cutoff,
            "seed": self.seed,
        }

    # -- policy -------------------------------------------------------------------------------------------

    def _sigma_of(self, log_sigma_minus_c: float) -> float:
        log_sigma = min(log_sigma_minus_c + self._log_sigma_c, self._log_sigma_max)
        return max(math.exp(log_sigma), self.sigma_min)

    def _policy_at(self, ids: np.ndarray) -> tuple[float, float]:
        w = self._set.read(ids)
        return float(w[1].sum()), self._sigma_of(float(w[2].sum()))

    def mean_action(self, x: Any = None) -> float:
        """The policy mean mu at ``x`` (default: the current state): the deterministic deployed action."""
        if x is None:
            return self._mu
        return self._policy_at(_features(x, self.num_features))[0]

    def policy(self, x: Any) -> tuple[float, float]:
        """(mu, sigma) of the policy at features ``x``, without learning."""
        return self._policy_at(_features(x, self.num_features))

    def log_prob(self, action: float, x: Any) -> float:
        """log pi(action | x) of the Gaussian policy."""
        mu, sigma = self.policy(x)
        z = (float(action) - mu) / sigma
        return -0.5 * z * z - math.log(sigma) - 0.5 * _LOG_2PI

    def grad_log_pi(self, action: float, x: Any) -> tuple[np.ndarray, np.ndarray]:
        """Dense gradients of log pi(action | x) with respect to u_mu and u_sigma.

        ``(a - mu) / sigma^2 x`` and ``((a - mu)^2 / sigma^2 - 1) x`` (zero for u_sigma where sigma sits on
        its floor or ceiling). The learner's actor features are these times sigma^2.
        """
        ids = _features(x, self.num_features)
        mu, sigma = self._policy_at(ids)
        count = np.bincount(ids, minlength=self.num_features).astype(float)
        d = float(action) - mu
        raw = float(self._set.read(ids)[2].sum()) + self._log_sigma_c
        clamped = raw > self._log_sigma_max or math.exp(raw) < self.sigma_min
        g_sigma = 0.0 if clamped else d * d / (sigma * sigma) - 1.0
        return d / (sigma * sigma) * count, g_sigma * count

    # -- learning -----------------------------------------------------------------------------------------

    def start(self, x: Any) -> None:
        """Begin a new episode in the state with features ``x``: traces are cleared, no action is held."""
        ids = _features(x, self.num_features)
        s = self._set
        s.clear()
        p = s.insert(ids)
        self._x, self._dup = ids, s.has_duplicates(p)
        self._read_current(p)
        self._action = None
        self._delta = 0.0

    def _read_current(self, p: np.ndarray) -> None:
        v, mu, log_sigma = self._set.w[:, p].sum(axis=1)
        self._value, self._mu = float(v), float(mu)
        self._sigma = self._sigma_of(float(log_sigma))

    def act(self) -> float:
        """Sample an action a ~ N(mu, sigma^2) in the current state and hold it for the next update.

        The sample is not bounded: the caller bounds what it sends to the joint, while the learner keeps the
        sample so that its compatible features stay unbiased.
        """
        if self._x is None:
            raise RuntimeError("call start(x) before act()")
        self._action = self._mu + self._sigma * float(self._rng.standard_normal())
        return self._action

    def hold(self, action: float) -> None:
        """Hold a given action (e.g. one taken by another controller) for the next update."""
        self._action = _finite("action", action)

    def update(self, reward: float, x_next: Any) -> float:
        """One critic + actor step for the held action, then move to ``x_next``; returns delta.

        The held action persists: several updates may follow one :meth:`act`.
        """
        if self._action is None:
            raise RuntimeError("call act() (or hold()) before update()")
        r = _finite("reward", reward)
        ids_next = _features(x_next, self.num_features)
        s = self._set
        d = self._action - self._mu
        g = self._grad
        g[1] = d
        g[2] = d * d - self._sigma * self._sigma
        s.decay(self.gamma * self.lambda_)
        s.add(s.pos[self._x], g, self._dup)
        s.cull()
        p = s.pos[self._x]
        p_next = s.insert(ids_next)
        v = float(s.w[0, p].sum())
        v_next = float(s.w[0, p_next].sum())
        delta = r + self.gamma * v_next - v
        np.multiply(self._alphas, delta, out=self._coef)
        s.step_weights(self._coef)
        self._x, self._dup = ids_next, s.has_duplicates(p_next)
        self._read_current(p_next)
        self._delta = delta
        return delta

    def step(self, reward: float, x_next: Any) -> float:
        """:meth:`update` then :meth:`act`: one pass of the algorithm's loop; returns the next action."""
        self.update(reward, x_next)
        return self.act()

    # -- read-outs ----------------------------------------------------------------------------------------

    @property
    def mu(self) -> float:
        """Policy mean in the current state."""
        return self._mu

    @property
    def sigma(self) -> float:
        """Policy standard deviation in the current state (never below ``sigma_min``)."""
        return self._sigma

    @property
    def action(self) -> float | None:
        """The held action, or None before the first :meth:`act` of an episode."""
        return self._action

    @property
    def value(self) -> float:
        """The critic's estimate w . x of the current state."""
        return self._value

    @property
    def td_error(self) -> float:
        """The TD error delta of the last update."""
        return self._delta

    @property
    def num_traced(self) -> int:
        """How many features currently carry a trace."""
        return self._set.size

    def predict(self, x: Any) -> float:
        """The critic's value estimate of any features (no learning)."""
        return float(self._set.read(_features(x, self.num_features))[0].sum())

    # -- persistence --------------------------------------------------------------------------------------

    def state_dict(self) -> dict:
        """The learned weights as plain arrays: ``w`` (critic), ``u_mu``, ``u_sigma``, each (num_features,).

        Traces are not part of the state: a restored learner starts a new episode.
        """
        self._set.sync()
        return {
            "w": self._weights[0].copy(),
            "u_mu": self._weights[1].copy(),
            "u_sigma": self._weights[2].copy(),
        }

    @classmethod
    def from_arrays(
        cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray], seed: int | None = None
    ) -> ACRL:
        """Rebuild from :meth:`config` and :meth:`state_dict` (``seed`` overrides the stored one)."""
        learner = cls(
            num_features=config["num_features"],
            alpha_v=config["alpha_v"],
            alpha_mu=config["alpha_mu"],
            alpha_sigma=config["alpha_sigma"],
            gamma=config["gamma"],
            lambda_=config["lambda"],
            sigma_c=config["sigma_c"],
            sigma_min=config["sigma_min"],
            sigma_max=config["sigma_max"],
            trace_cutoff=config["trace_cutoff"],
            seed=config.get("seed") if seed is None else seed,
        )
        for row, key in enumerate(("w", "u_mu", "u_sigma")):
            a = np.asarray(arrays[key], dtype=float)
            if a.shape != (learner.num_features,):
                raise ValueError(f"{key} has shape {a.shape}, expected ({learner.num_features},)")
            if not np.isfinite(a).all():
                raise ValueError(f"{key} contains non-finite values")
            learner._weights[row] = a
        return learner
