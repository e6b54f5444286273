"""TD(lambda) predictions on sparse binary features, and general value functions (a Horde of them).

:class:`TDLambda` is one learner written as the algorithm reads; :class:`TDLambdaGroup` runs several
independent learners in the same numpy calls, and the tests check it against :class:`TDLambda`. With
accumulating traces, one step from the state with features ``x`` to ``x'`` with cumulant ``c``::

    delta = c + gamma w . x' - w . x
    e = gamma lambda e + x
    w += step delta e

and true online TD(lambda) (van Seijen & Sutton), with ``V = w . x`` and ``V_old`` the previous step's
``w . x'``::

    e = gamma lambda e + (1 - step gamma lambda e . x) x
    w += step (delta + V - V_old) e - step (V - V_old) x

``step`` is the step size as an update uses it: a preset's ``alpha`` (the numerator, as the thesis writes
it) over the number of active features m.

A GVF with discount gamma predicts ``P = sum_k gamma^k c_{t+k+1}``; ``P (1 - gamma)`` is back in the
cumulant's units, a (1 - gamma)-weighted average of its future over about ``1 / (1 - gamma)`` updates. The
thesis predicts each target joint angle this way; a :class:`Horde` runs several GVFs on one tile coder.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.learning.group import (
    DEFAULT_CULL_INTERVAL,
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
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.learning.traces import SparseTraces

_REQUIRED = ("alpha", "gamma", "lambda")
#: The keys a ``td`` preset section may leave out (the preset schema takes them from here).
OPTIONAL_KEYS = ("trace_cutoff", "trace_cull_interval", "true_online")


def td_parameters(config: Mapping[str, Any], num_active: int) -> dict:
    """Constructor arguments from a preset's ``td`` mapping: ``alpha`` there is the numerator over m."""
    c = preset_section(config, "td", _REQUIRED, OPTIONAL_KEYS)
    return {
        "step": float(c["alpha"]) / int(num_active),
        "gamma": c["gamma"],
        "lambda_": c["lambda"],
        "trace_cutoff": c.get("trace_cutoff", DEFAULT_TRACE_CUTOFF),
        "true_online": c.get("true_online", False),
        "cull_interval": c.get("trace_cull_interval", DEFAULT_CULL_INTERVAL),
    }


#: The settings a learner is rebuilt from (``from_arrays``), under the names its files use.
SETTINGS = ("num_features", "step", "gamma", "lambda", "trace_cutoff", "true_online", "cull_interval",
            "repeats")


class TDSettings:
    """The settings both forms of the learner hold beside their weights, checked in one place.

    The constructors of :class:`TDLambda` and :class:`TDLambdaGroup` take them:

    Args:
        num_features: length of each weight vector (``TileCoder.size``).
        step: step size as an update uses it (a preset's ``alpha`` over m; :func:`td_parameters`).
        gamma: discount per step; lambda_: trace decay.
        trace_cutoff: traces below this are dropped, every ``cull_interval`` steps.
        true_online: van Seijen & Sutton's true online TD(lambda) (dutch traces).
        repeats: whether feature vectors can repeat an index (hashed tile coders).
    """

    num_features: int
    trace_cutoff: float
    cull_interval: int
    repeats: bool

    def _settle(self, step: float, gamma: float, lambda_: float, true_online: bool) -> None:
        self.step = positive("step", step)
        self.gamma = unit_interval("gamma", gamma)
        self.lambda_ = unit_interval("lambda", lambda_)
        self.true_online = bool(true_online)

    def config(self) -> dict:
        """The :data:`SETTINGS` as a JSON-compatible mapping (for ``from_arrays``)."""
        return {name: getattr(self, "lambda_" if name == "lambda" else name) for name in SETTINGS}


class TDLambda(TDSettings):
    """One linear TD(lambda) learner, accumulating traces or true online TD(lambda).

    The reference form, kept on purpose beside :class:`TDLambdaGroup`: a dense weight vector and plain
    sparse traces, written as the algorithm reads, for the tests to check the group against. Its
    arguments are :class:`TDSettings`' (``repeats`` is accepted for symmetry with the group: repeated
    indices are always handled here).
    """

    def __init__(
        self, num_features: int, step: float, gamma: float, lambda_: float,
        trace_cutoff: float = DEFAULT_TRACE_CUTOFF, true_online: bool = False,
        cull_interval: int = DEFAULT_CULL_INTERVAL, repeats: bool = True,
    ) -> None:
        self.num_features = int(num_features)
        if self.num_features < 1:
            raise ValueError("num_features must be >= 1")
        self._settle(step, gamma, lambda_, true_online)
        self.trace_cutoff = positive("trace_cutoff", trace_cutoff)
        self.cull_interval = checked_interval(cull_interval)
        self.repeats = bool(repeats)
        self.w = np.zeros(self.num_features)
        self.traces = SparseTraces(1, self.num_features, self.trace_cutoff)
        self._x: np.ndarray | None = None
        self._updates = 0  # since construction: traces are culled every cull_interval of them
        self._v_old = 0.0
        self.value = 0.0  # w . x of the current state
        self.td_error = 0.0

    @classmethod
    def from_config(
        cls, config: Mapping[str, Any], num_features: int, num_active: int, repeats: bool = True
    ) -> TDLambda:
        """Build from a preset's ``td`` mapping: ``alpha`` there is the numerator of ``alpha / m``."""
        return cls(num_features, **td_parameters(config, num_active), repeats=repeats)

    def predict(self, x: Any) -> float:
        """The value estimate w . x of any features, no learning."""
        return float(self.w[active_features(x, self.num_features)].sum())

    def start(self, x: Any) -> None:
        """Begin a new episode in the state with features ``x``: traces are cleared."""
        self._x = active_features(x, self.num_features).copy()
        self.traces.clear()
        self.value = float(self.w[self._x].sum())
        self._v_old = 0.0
        self.td_error = 0.0

    def update(self, cumulant: float, x_next: Any) -> float:
        """One TD(lambda) step from the current state to ``x_next``; returns the TD error."""
        if self._x is None:
            raise RuntimeError("call start(x) before update()")
        c = finite_scalar("cumulant", cumulant)
        x, x_next = self._x, active_features(x_next, self.num_features)  # checked before anything changes
        v, beta = self.value, self.gamma * self.lambda_
        if self.true_online:  # e = gamma lambda e + (1 - step gamma lambda e . x) x
            e_dot_x = float(self.traces.at(x)[0].sum())
            self.traces.decay(beta)
            self.traces.add(x, np.array([1.0 - self.step * beta * e_dot_x]))
        else:  # e = gamma lambda e + x
            self.traces.decay(beta)
            self.traces.add(x, np.array([1.0]))
        self._updates += 1
        if self._updates % self.cull_interval == 0:
            self.traces.cull()
        v_next = float(self.w[x_next].sum())
        delta = c + self.gamma * v_next - v
        traced, e = self.traces.ids, self.traces.values[0]
        if self.true_online:  # w += step (delta + V - V_old) e - step (V - V_old) x
            self.w[traced] += self.step * (delta + v - self._v_old) * e
            np.add.at(self.w, x, -self.step * (v - self._v_old))
            self._v_old = v_next
        else:  # w += step delta e
            self.w[traced] += self.step * delta * e
        self._x = x_next.copy()
        self.value = float(self.w[self._x].sum())
        self.td_error = delta
        return delta

    @property
    def num_traced(self) -> int:
        """How many features carry a trace."""
        return self.traces.size

    def state_dict(self) -> dict:
        """The learned weights ``{"w": (num_features,)}``; traces are not part of the state."""
        return {"w": self.w.copy()}

    @classmethod
    def from_arrays(cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> TDLambda:
        """Rebuild from :meth:`config` and :meth:`state_dict`; call :meth:`start` before updating."""
        kwargs = lambda_renamed(config)
        kwargs.pop("learners", None)
        td = cls(**kwargs)
        td.w = weight_vector(arrays, "w", td.num_features)
        return td


class TDLambdaGroup(TDSettings, LearnerGroup):
    """Independent linear TD(lambda) learners, accumulating traces or true online TD(lambda): the fast
    form, several learners in the same numpy calls. ``learners`` is how many (each with its own weights
    and traces); the other arguments are :class:`TDSettings`'.
    """

    def __init__(
        self, learners: int, num_features: int, step: float, gamma: float, lambda_: float,
        trace_cutoff: float = DEFAULT_TRACE_CUTOFF, true_online: bool = False,
        cull_interval: int = DEFAULT_CULL_INTERVAL, repeats: bool = True,
    ) -> None:
        super().__init__(learners, num_features, trace_cutoff, cull_interval, repeats)
        self._settle(step, gamma, lambda_, true_online)
        self._v_old = np.zeros(self.learners)
        self._coef = np.zeros((1, self.learners))
        self._ones = np.ones((1, self.learners))

    @classmethod
    def from_config(cls, config: Mapping[str, Any], learners: int, num_features: int, num_active: int,
                    repeats: bool = True) -> TDLambdaGroup:
        """Build from a preset's ``td`` mapping: ``alpha`` there is the numerator of ``alpha / m``."""
        return cls(learners, num_features, **td_parameters(config, num_active), repeats=repeats)

    def config(self) -> dict:
        """:meth:`TDSettings.config` with the number of learners (for :meth:`from_arrays`)."""
        return {"learners": self.learners, **super().config()}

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
        c = finite_vector("cumulant", cumulants, self.learners)
        g_next, m_next = self._global(x_next)  # checked before anything changes
        s, beta, m = self._traces, self.gamma * self.lambda_, self._m
        v = self._value  # w . x, computed after the last step
        if self.true_online:
            ex = s.trace_sums(self._p, m)
            s.decay(beta)
            s.add_traces(self._p, (1.0 - self.step * beta * ex)[None, :], m, self._chain)
        else:
            s.decay(beta)
            s.add_traces(self._p, self._ones, m, self._chain)
        p_next, chain_next = self._advance(g_next)
        v_next = s.sums(p_next, m_next, row=0)
        delta = c + self.gamma * v_next - v
        if self.true_online:
            self._coef[0] = self.step * (delta + v - self._v_old)
            s.step_weights(self._coef)
            s.add_weights(0, self._p, np.repeat(-self.step * (v - self._v_old), m), self._chain)
            self._v_old = v_next
        else:
            self._coef[0] = self.step * delta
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
        td = cls(**lambda_renamed(config))
        td._load(arrays, ("w",))
        return td


class GVF:
    """One prediction of a :class:`Horde`: its name, what it accumulates, and its read-outs."""

    def __init__(self, horde: Horde, index: int, name: str, cumulant: str) -> None:
        self._horde, self.index, self.name, self.cumulant = horde, index, name, cumulant

    @property
    def gamma(self) -> float:
        """The discount per update."""
        return self._horde.td.gamma

    @property
    def prediction(self) -> float:
        """The raw prediction P of the current state [cumulant units x steps]."""
        return float(self._horde.predictions()[self.index])

    @property
    def normalized(self) -> float:
        """P (1 - gamma), in the cumulant's own units."""
        return float(self._horde.normalized()[self.index])

    def timescale(self, period: float) -> float:
        """The expected horizon 1 / (1 - gamma) in seconds, for updates every ``period`` seconds."""
        return float(period) / (1.0 - self.gamma) if self.gamma < 1.0 else float("inf")


class Horde:
    """GVFs that share one tile coder and are updated together, one cumulant each.

    Args:
        coder: the shared tile coder.
        td: their learners, one per GVF (``td.learners`` of them, ``coder.size`` features each).
        names: the GVFs' names; cumulants: what each accumulates (e.g. ``"wrist_flexion/angle"``).
    """

    def __init__(
        self, coder: TileCoder, td: TDLambdaGroup, names: Sequence[str], cumulants: Sequence[str]
    ) -> None:
        if len(names) != td.learners or len(cumulants) != td.learners:
            raise ValueError(f"need {td.learners} names and cumulants, got {len(names)} and {len(cumulants)}")
        if td.num_features != coder.size:
            raise ValueError(f"the learners have {td.num_features} features, the coder {coder.size}")
        self.coder, self.td = coder, td
        self.gvfs = [GVF(self, i, str(n), str(c)) for i, (n, c) in enumerate(zip(names, cumulants))]
        self._started = False

    @classmethod
    def from_preset(cls, preset: Mapping[str, Any], names: Sequence[str], cumulants: Sequence[str]) -> Horde:
        """One GVF per name/cumulant pair, all with the preset's ``tiles`` and ``td`` parameters."""
        if not names:
            raise ValueError("a Horde needs at least one GVF")
        coder = TileCoder.from_config(preset["tiles"])
        td = TDLambdaGroup.from_config(
            preset["td"], len(names), coder.size, coder.num_active, repeats=coder.memory_size is not None
        )
        return cls(coder, td, names, cumulants)

    @property
    def names(self) -> list:
        """The GVFs' names, in order."""
        return [g.name for g in self.gvfs]

    @property
    def cumulants(self) -> list:
        """What each GVF accumulates, in order."""
        return [g.cumulant for g in self.gvfs]

    def reset(self) -> None:
        """Start a new episode at the next :meth:`update` (traces are cleared)."""
        self._started = False

    def update(self, signals: Any, cumulants: Sequence[float]) -> np.ndarray:
        """Code ``signals`` (the new state), update every GVF with its cumulant, return P (1 - gamma) each.

        The first call of an episode only sets the state (nothing to learn from yet); ``cumulants`` is the
        signal received on arriving in this state.
        """
        if len(cumulants) != len(self.gvfs):
            raise ValueError(f"expected {len(self.gvfs)} cumulants, got {len(cumulants)}")
        x = np.broadcast_to(self.coder.active(signals), (self.td.learners, self.coder.num_active))
        if self._started:
            self.td.update(cumulants, x)
        else:
            self.td.start(x)
        self._started = True
        return self.normalized()

    def predictions(self) -> np.ndarray:
        """Raw predictions P of the current state, one per GVF."""
        return self.td.value

    def normalized(self) -> np.ndarray:
        """P (1 - gamma), one per GVF."""
        return self.td.value * (1.0 - self.td.gamma)

    def state_dict(self) -> dict:
        """Weights ``w`` (GVFs, features) as plain arrays."""
        return self.td.state_dict()

    def config(self) -> dict:
        """Everything but the weights, JSON-compatible: the coder, the learners, names and cumulants."""
        return {
            "tiles": self.coder.config(),
            "td": self.td.config(),
            "names": self.names,
            "cumulants": self.cumulants,
        }

    @classmethod
    def from_arrays(cls, config: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> Horde:
        """Rebuild from :meth:`config` and :meth:`state_dict`; the next :meth:`update` starts an episode."""
        coder = TileCoder.from_config(config["tiles"])
        return cls(
            coder, TDLambdaGroup.from_arrays(config["td"], arrays), config["names"], config["cumulants"]
        )
