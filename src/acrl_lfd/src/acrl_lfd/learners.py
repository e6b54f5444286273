"""TD(lambda) and the continuous actor-critic (ACRL) on sparse binary features.

Features are arrays of active indices (from :class:`acrl_lfd.tiles.TileCoder`); a repeated index (a hash
collision) is a feature of value 2. Traces are accumulating and kept on an active set
(:class:`acrl_lfd.traces.ActiveTraces`): equal to dense traces except that entries below ``trace_cutoff``
are zero. Step sizes are passed as they are used; ``from_config`` divides a preset's numerators by the number
of active features ``m``, so that one update moves a prediction by about ``alpha * delta``.

The ACRL step, for each learned joint (the continuous actor-critic of Degris, Pilarski & Sutton 2012 that the
thesis uses)::

    mu = u_mu . x,   sigma = max(exp(u_sigma . x + log sigma_c), sigma_min),   a ~ N(mu, sigma^2)
    delta = r + gamma w . x' - w . x
    e_v     = gamma lambda e_v     + x                         w       += alpha_v     delta e_v
    e_mu    = gamma lambda e_mu    + (a - mu) x                u_mu    += alpha_mu    delta e_mu
    e_sigma = gamma lambda e_sigma + ((a - mu)^2 - sigma^2) x  u_sigma += alpha_sigma delta e_sigma

The actor's features are the compatible features grad log pi scaled by sigma^2, which keeps the mean's step
bounded as sigma shrinks.

:class:`ACRL` and :class:`TDLambda` are single learners. :class:`ACRLGroup` and :class:`TDLambdaGroup` hold
several independent learners of the same kind (one per learned joint, one per prediction) and update them in
the same numpy calls, which is several times cheaper than updating them one by one.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from acrl_lfd.traces import ActiveTraces

_LOG_2PI = math.log(2.0 * math.pi)

# Defaults for presets that do not say.
DEFAULT_TRACE_CUTOFF = 1e-6
DEFAULT_CULL_INTERVAL = 8
DEFAULT_SIGMA_MAX = 1e3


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


def _finite_vector(name: str, values: Any, n: int) -> np.ndarray:
    v = np.array(values, dtype=float, ndmin=1)
    if v.shape != (n,):
        v = v.reshape(-1)
        if v.size != n:
            raise ValueError(f"expected {n} {name} value(s), got {v.size}")
    if not math.isfinite(v.sum()) and not np.isfinite(v).all():
        raise ValueError(f"{name} must be finite, got {v.tolist()}")
    return v


class _Group:
    """What the learner groups share: feature checking, the trace store, read-outs of any features."""

    ROWS = 1

    def __init__(
        self, learners: int, num_features: int, trace_cutoff: float, cull_interval: int, repeats: bool
    ) -> None:
        self.learners = int(learners)
        if self.learners < 1:
            raise ValueError("learners must be >= 1")
        self.num_features = int(num_features)
        if self.num_features < 1:
            raise ValueError("num_features must be >= 1")
        self.trace_cutoff = _positive("trace_cutoff", trace_cutoff)
        self.cull_interval = int(cull_interval)
        self.repeats = bool(repeats)
        self._traces = ActiveTraces(
            self.ROWS, self.learners, self.num_features, self.trace_cutoff, self.cull_interval, self.repeats
        )
        self._column_offsets = self._traces.offsets[:, None]
        self._g: np.ndarray | None = None
        self._p = np.zeros(0, dtype=np.intp)
        self._m = 0
        self._chain: list = []
        self._layout = -1
        self._value = np.zeros(self.learners)  # w . x of the current state
        self._delta = np.zeros(self.learners)  # the last update's TD errors

    def _global(self, x: Any) -> tuple[np.ndarray, int]:
        ids = np.asarray(x)
        if ids.ndim == 1 and self.learners == 1:
            ids = ids[None, :]
        if ids.ndim != 2 or ids.shape[0] != self.learners or ids.shape[1] == 0 or ids.dtype.kind not in "iu":
            raise ValueError(
                f"features must be a non-empty integer array of active indices, shape ({self.learners}, m)"
            )
        # one reduction checks both ends: as unsigned integers, negative indices are huge
        unsigned = ids.view(np.uint64) if ids.dtype == np.int64 else ids.astype(np.int64).view(np.uint64)
        if np.maximum.reduce(unsigned, axis=None) >= self.num_features:
            raise ValueError(f"feature index out of range [0, {self.num_features})")
        return (ids + self._column_offsets).reshape(-1), int(ids.shape[1])

    def _begin(self, x: Any) -> None:
        s = self._traces
        g, m = self._global(x)
        s.clear()
        self._g, self._m = g, m
        self._chain = s.chain(g)
        self._p = s.insert(g, self._chain)
        self._layout = s.layout

    def _advance(self, g_next: np.ndarray) -> tuple[np.ndarray, list]:
        """Cull if due, bring the next state's ids in; returns their positions and repeat chain (and
        refreshes the current state's positions)."""
        s = self._traces
        if s.due():
            s.cull()
        chain = s.chain(g_next)
        p_next = s.insert(g_next, chain)
        if s.layout != self._layout:
            self._p = s.pos[self._g]
            self._layout = s.layout
        return p_next, chain

    def _read(self, x: Any) -> np.ndarray:
        g, m = self._global(x)
        return self._traces.read(g).reshape(self.ROWS, self.learners, m).sum(axis=2)

    def predict(self, x: Any) -> np.ndarray:
        """The (critics') value estimates w . x of any features (learners, m), no learning."""
        return self._read(x)[0]

    @property
    def value(self) -> np.ndarray:
        """The value estimates w . x of the current state, after the last update."""
        return self._value.copy()

    @property
    def td_error(self) -> np.ndarray:
        """The TD errors of the last update."""
        return self._delta.copy()

    @property
    def num_traced(self) -> int:
        """How many features carry a trace, over all learners."""
        return self._traces.size

    def _weights(self) -> np.ndarray:
        self._traces.sync()
        return self._traces.full.T.reshape(self.ROWS, self.learners, self.num_features)

    def _load(self, arrays: Mapping[str, np.ndarray], keys: tuple) -> None:
        full = self._traces.full
        for row, key in enumerate(keys):
            a = np.asarray(arrays[key], dtype=float)
            if a.ndim == 1 and self.learners == 1:
                a = a[None, :]
            if a.shape != (self.learners, self.num_features):
                raise ValueError(
                    f"{key} has shape {a.shape}, expected ({self.learners}, {self.num_features})"
                )
            if not np.isfinite(a).all():
                raise ValueError(f"{key} contains non-finite values")
            full[:, row] = a.reshape(-1)


class TDLambdaGroup(_Group):
    """Independent linear TD(lambda) learners, accumulating traces or true online TD(lambda).

    Args:
        learners: how many learners (each with its own weights and traces).
        num_features: length of each weight vector (``TileCoder.size``).
        alpha: step size (already divided by the number of active features).
        gamma: discount per step; lambda_: trace decay.
        trace_cutoff: traces below this are dropped, every ``cull_interval`` steps.
        true_online: van Seijen & Sutton's true online TD(lambda) (dutch traces).
        repeats: whether feature vectors can repeat an index (hashed tile coders).
    """

    def __init__(
        self,
        learners: int,
        num_features: int,
        alpha: float,
        gamma: float,
        lambda_: float,
        trace_cutoff: float = DEFAULT_TRACE_CUTOFF,
        true_online: bool = False,
        cull_interval: int = DEFAULT_CULL_INTERVAL,
        repeats: bool = True,
    ) -> None:
        super().__init__(learners, num_features, trace_cutoff, cull_interval, repeats)
        self.alpha = _positive("alpha", alpha)
        self.gamma = _unit("gamma", gamma)
        self.lambda_ = _unit("lambda", lambda_)
        self.true_online = bool(true_online)
        self._v_old = np.zeros(self.learners)
        self._coef = np.zeros((1, self.learners))
        self._ones = np.ones((1, self.learners))

    @classmethod
    def from_config(
        cls,
        config: Mapping[str, Any],
        learners: int,
        num_features: int,
        num_active: int,
        repeats: bool = True,
    ) -> TDLambdaGroup:
        """Build from a preset's ``td`` mapping: ``alpha`` there is the numerator of ``alpha / m``."""
        return cls(learners, num_features, **_td_kwargs(config, num_active), repeats=repeats)

    def config(self) -> dict:
        """Hyperparameters as a JSON-compatible mapping (for :meth:`from_arrays`)."""
        return {
            "learners": self.learners,
            "num_features": self.num_features,
            "alpha": self.alpha,
            "gamma": self.gamma,
            "lambda": self.lambda_,
            "trace_cutoff": self.trace_cutoff,
            "true_online": self.true_online,
            "cull_interval": self.cull_interval,
            "repeats": self.repeats,
        }

    def start(self, x: Any) -> None:
        """Begin a new episode in the state with features ``x`` (learners, m): traces are cleared."""
        self._begin(x)
        self._value = self._traces.sums(self._p, self._m, row=0)
        self._v_old[:] = 0.0
        self._delta[:] = 0.0

    def update(self, cumulants: Any, x_next: Any) -> np.ndarray:
        """One TD(lambda) step of every learner from the current state to ``x_next``; returns the deltas."""
        if self._g is None:
            raise RuntimeError("call start(x) before update()")
        c = _finite_vector("cumulant", cumulants, self.learners)
        g_next, m_next = self._global(x_next)  # checked before anything changes
        s, beta, m = self._traces, self.gamma * self.lambda_, self._m
        v = self._value  # w . x, computed after the last step
        if self.true_online:
            ex = s.trace_sums(self._p, m)
            s.decay(beta)
            s.add_traces(self._p, (1.0 - self.alpha * beta * ex)[None, :], m, self._chain)
        else:
            s.decay(beta)
            s.add_traces(self._p, self._ones, m, self._chain)
        p_next, chain_next = self._advance(g_next)
        v_next = s.sums(p_next, m_next, row=0)
        delta = c + self.gamma * v_next - v
        if self.true_online:
            self._coef[0] = self.alpha * (delta + v - self._v_old)
            s.step_weights(self._coef)
            s.add_weights(0, self._p, np.repeat(-self.alpha * (v - self._v_old), m), self._chain)
            self._v_old = v_next
        else:
            self._coef[0] = self.alpha * delta
            s.step_weights(self._coef)
        self._g, self._m, self._p = g_next, m_next, p_next
        self._chain = chain_next
        self._value = s.sums(p_next, m_next, row=0)
        self._delta = delta
        return delta.copy()

    def state_dict(self) -> dict:
        """The learned weights: ``{"w": (learners, num_features)}``; traces are not part of the state."""
        return {"w": self._weights()[0].copy()}

    @classmethod
    def from_arrays(cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> TDLambdaGroup:
        """Rebuild from :meth:`config` and :meth:`state_dict`; call :meth:`start` before updating."""
        td = cls(**_rename(config))
        td._load(arrays, ("w",))
        return td


def _rename(config: Mapping[str, Any]) -> dict:
    out = dict(config)
    out["lambda_"] = out.pop("lambda")
    return out


_TD_KEYS = ("alpha", "gamma", "lambda")
_TD_OPTIONAL = ("trace_cutoff", "trace_cull_interval", "true_online")
_ACRL_KEYS = ("alpha_v", "alpha_mu", "alpha_sigma_over_alpha_mu", "gamma", "lambda", "sigma_c", "sigma_min")
_ACRL_OPTIONAL = ("sigma_max", "trace_cutoff", "trace_cull_interval")


def _checked(config: Mapping[str, Any], section: str, required: tuple, optional: tuple) -> Mapping[str, Any]:
    missing = [k for k in required if k not in config]
    unknown = sorted(set(config) - set(required) - set(optional))
    if missing or unknown:
        raise ValueError(f"the {section!r} preset section lacks {missing} / has unknown keys {unknown}")
    return config


def _td_kwargs(config: Mapping[str, Any], num_active: int) -> dict:
    c = _checked(config, "td", _TD_KEYS, _TD_OPTIONAL)
    return {
        "alpha": float(c["alpha"]) / int(num_active),
        "gamma": c["gamma"],
        "lambda_": c["lambda"],
        "trace_cutoff": c.get("trace_cutoff", DEFAULT_TRACE_CUTOFF),
        "true_online": c.get("true_online", False),
        "cull_interval": c.get("trace_cull_interval", DEFAULT_CULL_INTERVAL),
    }


def _acrl_kwargs(config: Mapping[str, Any], num_active: int) -> dict:
    c = _checked(config, "acrl", _ACRL_KEYS, _ACRL_OPTIONAL)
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
    }


class ACRLGroup(_Group):
    """Independent continuous actor-critic learners (one per learned joint), updated together.

    Args:
        learners: how many learners (each with its own critic, policy, traces).
        num_features: length of each weight vector (``TileCoder.size``).
        alpha_v, alpha_mu, alpha_sigma: step sizes of the critic, the mean and the deviation.
        gamma: discount per update; lambda_: trace decay (critic and actor).
        sigma_c: the deviation of a fresh policy (sigma = exp(u_sigma . x + log sigma_c)).
        sigma_min: the floor on sigma; sigma_max: a ceiling that only guards exp() against overflow.
        trace_cutoff: traces below this are dropped, every ``cull_interval`` updates.
        repeats: whether feature vectors can repeat an index (hashed tile coders).
        seed: seed of the action noise (``np.random.default_rng``).
    """

    ROWS = 3  # critic w, mean u_mu, deviation u_sigma; with the traces e_v, e_mu, e_sigma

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
        repeats: bool = True,
        seed: int | None = None,
    ) -> None:
        super().__init__(learners, num_features, trace_cutoff, cull_interval, repeats)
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
        self.seed = None if seed is None else int(seed)
        self._log_sigma_c = math.log(self.sigma_c)
        self._log_sigma_max = math.log(self.sigma_max)
        self._rng = np.random.default_rng(self.seed)
        self._alphas = np.array([[self.alpha_v], [self.alpha_mu], [self.alpha_sigma]])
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
        return cls(learners, num_features, **_acrl_kwargs(config, num_active), repeats=repeats, seed=seed)

    @classmethod
    def for_coder(
        cls, config: Mapping[str, Any], coder: Any, learners: int, seed: int | None = None
    ) -> ACRLGroup:
        """Build for a :class:`~acrl_lfd.tiles.TileCoder` (its size, m, and whether it hashes)."""
        return cls.from_config(
            config, learners, coder.size, coder.num_active, seed, coder.memory_size is not None
        )

    def config(self) -> dict:
        """Hyperparameters (step sizes as used) as a JSON-compatible mapping, for :meth:`from_arrays`."""
        return {
            "learners": self.learners,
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
            "cull_interval": self.cull_interval,
            "repeats": self.repeats,
            "seed": self.seed,
        }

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
        z = (_finite_vector("action", actions, self.learners) - mu) / sigma
        return -0.5 * z * z - np.log(sigma) - 0.5 * _LOG_2PI

    def grad_log_pi(self, actions: Any, x: Any) -> tuple[np.ndarray, np.ndarray]:
        """Dense gradients of log pi(a | x) with respect to u_mu and u_sigma, each (learners, num_features).

        ``(a - mu) / sigma^2 x`` and ``((a - mu)^2 / sigma^2 - 1) x``, the latter zero where sigma sits on its
        floor or ceiling. The learner's actor features are these times sigma^2.
        """
        sums = self._read(x)
        mu, raw = sums[1], sums[2] + self._log_sigma_c
        sigma = self._sigma_of(sums[2])
        d = _finite_vector("action", actions, self.learners) - mu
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
        self._action = self._mu + self._sigma * self._rng.standard_normal(self.learners)
        return self._action.copy()

    def hold(self, actions: Any) -> None:
        """Hold given actions (e.g. ones another controller took) for the next update."""
        self._action = _finite_vector("action", actions, self.learners)

    def update(self, rewards: Any, x_next: Any) -> np.ndarray:
        """One critic + actor step of every learner for the held actions, then move to ``x_next``.

        Returns the TD errors. The held actions persist: several updates may follow one :meth:`act`.
        """
        if self._g is None:
            raise RuntimeError("call start(x) before update()")
        if self._action is None:
            raise RuntimeError("call act() (or hold()) before update()")
        r = _finite_vector("reward", rewards, self.learners)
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
        np.multiply(self._alphas, delta, out=self._coef)
        scaled = s.step_weights(self._coef)
        self._g, self._m, self._p = g_next, m_next, p_next
        self._chain = chain_next
        scaled *= sums[3:]
        scaled += sums[:3]
        self._set_current(scaled)
        self._delta = delta
        return delta.copy()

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

    @classmethod
    def from_arrays(
        cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray], seed: int | None = None
    ) -> ACRLGroup:
        """Rebuild from :meth:`config` and :meth:`state_dict` (``seed`` overrides the stored one)."""
        kwargs = _rename(config)
        if seed is not None:
            kwargs["seed"] = seed
        group = cls(**kwargs)
        group._load(arrays, ("w", "u_mu", "u_sigma"))
        return group


class _Single:
    """A group of one learner behind a scalar interface: what :class:`TDLambda` and :class:`ACRL` share."""

    group: Any
    _FORWARDED: tuple = ()

    def __getattr__(self, name: str) -> Any:
        if name in self._FORWARDED:
            return getattr(self.group, name)
        raise AttributeError(name)

    def config(self) -> dict:
        """Hyperparameters (step sizes as used) as a JSON-compatible mapping, for ``from_arrays``."""
        return self.group.config()

    def start(self, x: Any) -> None:
        """Begin a new episode in the state with features ``x`` (1-D active indices)."""
        self.group.start(x)

    def predict(self, x: Any) -> float:
        """The (critic's) value estimate w . x of any features, no learning."""
        return float(self.group.predict(x)[0])

    @property
    def value(self) -> float:
        """The value estimate w . x of the current state, after the last update."""
        return float(self.group._value[0])

    @property
    def td_error(self) -> float:
        """The TD error of the last update."""
        return float(self.group._delta[0])

    def state_dict(self) -> dict:
        """The learned weights of the group's :meth:`state_dict`, each (num_features,)."""
        return {k: v[0] for k, v in self.group.state_dict().items()}


class TDLambda(_Single):
    """One linear TD(lambda) learner (a :class:`TDLambdaGroup` of one) with a scalar interface.

    Args are those of :class:`TDLambdaGroup` without ``learners``.
    """

    _FORWARDED = ("num_features", "alpha", "gamma", "lambda_", "trace_cutoff", "true_online", "num_traced")

    def __init__(self, num_features: int, alpha: float, gamma: float, lambda_: float, **kwargs: Any) -> None:
        self.group = TDLambdaGroup(1, num_features, alpha, gamma, lambda_, **kwargs)

    @classmethod
    def from_config(
        cls, config: Mapping[str, Any], num_features: int, num_active: int, repeats: bool = True
    ) -> TDLambda:
        """Build from a preset's ``td`` mapping: ``alpha`` there is the numerator of ``alpha / m``."""
        learner = cls.__new__(cls)
        learner.group = TDLambdaGroup.from_config(config, 1, num_features, num_active, repeats)
        return learner

    def update(self, cumulant: float, x_next: Any) -> float:
        """One TD(lambda) step to ``x_next``; returns the TD error."""
        return float(self.group.update((cumulant,), x_next)[0])

    @classmethod
    def from_arrays(cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> TDLambda:
        """Rebuild from :meth:`config` and :meth:`state_dict`; call :meth:`start` before updating."""
        td = cls.__new__(cls)
        td.group = TDLambdaGroup.from_arrays(dict(config, learners=1), arrays)
        return td


class ACRL(_Single):
    """One continuous actor-critic learner (an :class:`ACRLGroup` of one) with a scalar interface.

    Args are those of :class:`ACRLGroup` without ``learners``.
    """

    _FORWARDED = (
        "num_features", "alpha_v", "alpha_mu", "alpha_sigma", "gamma", "lambda_", "sigma_c", "sigma_min",
        "sigma_max", "trace_cutoff", "seed", "num_traced",
    )  # fmt: skip

    def __init__(
        self,
        num_features: int,
        alpha_v: float,
        alpha_mu: float,
        alpha_sigma: float,
        gamma: float,
        lambda_: float,
        **kwargs: Any,
    ) -> None:
        self.group = ACRLGroup(1, num_features, alpha_v, alpha_mu, alpha_sigma, gamma, lambda_, **kwargs)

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
        learner = cls.__new__(cls)
        learner.group = ACRLGroup.from_config(config, 1, num_features, num_active, seed, repeats)
        return learner

    @classmethod
    def for_coder(cls, config: Mapping[str, Any], coder: Any, seed: int | None = None) -> ACRL:
        """Build for a :class:`~acrl_lfd.tiles.TileCoder` (its size, m, and whether it hashes)."""
        return cls.from_config(config, coder.size, coder.num_active, seed, coder.memory_size is not None)

    def act(self) -> float:
        """Sample a ~ N(mu, sigma^2) in the current state and hold it (unbounded; see ACRLGroup.act)."""
        return float(self.group.act()[0])

    def hold(self, action: float) -> None:
        """Hold a given action for the next update."""
        self.group.hold((action,))

    def update(self, reward: float, x_next: Any) -> float:
        """One critic + actor step for the held action, then move to ``x_next``; returns the TD error."""
        return float(self.group.update((reward,), x_next)[0])

    def step(self, reward: float, x_next: Any) -> float:
        """:meth:`update` then :meth:`act`; returns the next action."""
        self.update(reward, x_next)
        return self.act()

    def policy(self, x: Any) -> tuple[float, float]:
        """(mu, sigma) of the policy at features ``x``, without learning."""
        mu, sigma = self.group.policy(x)
        return float(mu[0]), float(sigma[0])

    def mean_action(self, x: Any = None) -> float:
        """The policy mean at ``x`` (default: the current state): the deterministic deployed action."""
        return float(self.group.mean_action(x)[0])

    def log_prob(self, action: float, x: Any) -> float:
        """log pi(action | x)."""
        return float(self.group.log_prob((action,), x)[0])

    def grad_log_pi(self, action: float, x: Any) -> tuple[np.ndarray, np.ndarray]:
        """Dense gradients of log pi(action | x) with respect to u_mu and u_sigma (see ACRLGroup)."""
        g_mu, g_sigma = self.group.grad_log_pi((action,), x)
        return g_mu[0], g_sigma[0]

    @property
    def mu(self) -> float:
        """Policy mean in the current state."""
        return float(self.group._mu[0])

    @property
    def sigma(self) -> float:
        """Policy standard deviation in the current state (never below ``sigma_min``)."""
        return float(self.group._sigma[0])

    @property
    def action(self) -> float | None:
        """The held action, or None before the first :meth:`act` of an episode."""
        a = self.group._action
        return None if a is None else float(a[0])

    @classmethod
    def from_arrays(
        cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray], seed: int | None = None
    ) -> ACRL:
        """Rebuild from :meth:`config` and :meth:`state_dict` (``seed`` overrides the stored one)."""
        learner = cls.__new__(cls)
        learner.group = ACRLGroup.from_arrays(dict(config, learners=1), arrays, seed)
        return learner
