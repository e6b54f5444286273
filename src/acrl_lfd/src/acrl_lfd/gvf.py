"""General value functions: TD(lambda) predictions of the discounted sum of a signal (a "cumulant").

A GVF with discount gamma predicts ``P = sum_k gamma^k c_{t+k+1}``; ``P (1 - gamma)`` is back in the
cumulant's units, a (1 - gamma)-weighted average of its future over about ``1 / (1 - gamma)`` updates. The
thesis predicts each target joint angle this way. A :class:`Horde` runs several GVFs on one tile coder, as
one :class:`~acrl_lfd.learners.TDLambdaGroup`.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.learners import TDLambdaGroup
from acrl_lfd.tiles import TileCoder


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
