"""General value functions: TD(lambda) predictions of the discounted sum of a signal (a "cumulant").

A GVF with discount gamma predicts ``P = sum_k gamma^k c_{t+k+1}``; ``P (1 - gamma)`` is back in the
cumulant's units, a (1 - gamma)-weighted average of its future over about ``1 / (1 - gamma)`` updates. The
thesis predicts each target joint angle this way. A :class:`Horde` runs several GVFs on one tile coder.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.learners import TDLambda
from acrl_lfd.tiles import TileCoder


class GVF:
    """One prediction: a name, what it accumulates, and its TD(lambda) learner."""

    def __init__(self, name: str, cumulant: str, td: TDLambda) -> None:
        self.name = name
        self.cumulant = cumulant
        self.td = td

    @property
    def gamma(self) -> float:
        """The discount per update."""
        return self.td.gamma

    @property
    def prediction(self) -> float:
        """The raw prediction P of the current state [cumulant units x steps]."""
        return self.td.value

    @property
    def normalized(self) -> float:
        """P (1 - gamma), in the cumulant's own units."""
        return self.td.value * (1.0 - self.td.gamma)

    def timescale(self, period: float) -> float:
        """The expected horizon 1 / (1 - gamma) in seconds, for updates every ``period`` seconds."""
        return float(period) / (1.0 - self.td.gamma) if self.td.gamma < 1.0 else float("inf")


class Horde:
    """GVFs that share one tile coder and are updated together, one cumulant each.

    Args:
        coder: the shared tile coder.
        gvfs: the predictions (their learners must have ``coder.size`` features).
    """

    def __init__(self, coder: TileCoder, gvfs: Sequence[GVF]) -> None:
        if not gvfs:
            raise ValueError("a Horde needs at least one GVF")
        for g in gvfs:
            if g.td.num_features != coder.size:
                raise ValueError(f"GVF {g.name!r} has {g.td.num_features} features, the coder {coder.size}")
        self.coder = coder
        self.gvfs = list(gvfs)
        self._started = False

    @classmethod
    def from_preset(cls, preset: Mapping[str, Any], names: Sequence[str], cumulants: Sequence[str]) -> Horde:
        """One GVF per name/cumulant pair, all with the preset's ``tiles`` and ``td`` parameters."""
        if len(names) != len(cumulants):
            raise ValueError("names and cumulants must have the same length")
        coder = TileCoder.from_config(preset["tiles"])
        gvfs = [
            GVF(n, c, TDLambda.from_config(preset["td"], coder.size, coder.num_active))
            for n, c in zip(names, cumulants)
        ]
        return cls(coder, gvfs)

    @property
    def names(self) -> list:
        """The GVFs' names, in order."""
        return [g.name for g in self.gvfs]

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
        x = self.coder.active(signals)
        for g, c in zip(self.gvfs, cumulants):
            if self._started:
                g.td.update(c, x)
            else:
                g.td.start(x)
        self._started = True
        return self.normalized()

    def predictions(self) -> np.ndarray:
        """Raw predictions P, one per GVF."""
        return np.array([g.prediction for g in self.gvfs])

    def normalized(self) -> np.ndarray:
        """P (1 - gamma), one per GVF."""
        return np.array([g.normalized for g in self.gvfs])
