"""The simulated Bento joints a learner acts on in offline training.

Each learned joint takes a velocity command once per update period and holds it for the period. The
command is clipped to the velocity bound, the joint's velocity follows it with an optional first-order
servo lag, and the angle stays inside the joint limits. Between updates the motion is integrated in
closed form, so one update costs a few array operations and no sub-steps, for one run's joints or a
batch of runs' alike.

With lag time constant tau and command c held for T, starting at velocity v0::

    v(t)     = c + (v0 - c) exp(-t / tau)
    theta(T) = theta(0) + c T + (v0 - c) tau (1 - exp(-T / tau))
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np


class JointPlant:
    """Velocity-commanded joints with limits, a velocity bound and an optional servo lag.

    The joints may be one run's learned joints or a batch of runs' (the seeds times the learned joints):
    the arithmetic is elementwise, so every joint moves exactly as it would in a plant of its own.
    ``positions`` and ``velocities`` are arrays, updated in place by :meth:`advance`.
    """

    def __init__(
        self,
        lower: Sequence[float],
        upper: Sequence[float],
        period: float,
        bound: float,
        lag: float = 0.0,
    ) -> None:
        self.lower = np.array(lower, dtype=np.float64).reshape(-1)
        self.upper = np.array(upper, dtype=np.float64).reshape(-1)
        if self.lower.shape != self.upper.shape or not (self.upper > self.lower).all():
            raise ValueError("joint limits must be parallel sequences with upper > lower")
        if not (period > 0 and bound > 0 and lag >= 0):
            raise ValueError("period and bound must be > 0 and lag >= 0")
        self.period = float(period)
        self.bound = float(bound)
        self.lag = float(lag)
        self._decay = math.exp(-self.period / self.lag) if self.lag > 0 else 0.0
        self._carry = self.lag * (1.0 - self._decay)
        n = self.lower.size
        self._command = np.zeros(n)
        self._spare = np.zeros(n)
        self.reset(0.5 * (self.lower + self.upper))

    def reset(self, position: Sequence[float]) -> None:
        """Place the joints at ``position`` (clamped to the limits), at rest; new position arrays."""
        values = np.array(position, dtype=float).reshape(-1)
        if values.size != self.lower.size:
            raise ValueError(f"expected {self.lower.size} joint positions, got {values.size}")
        self.positions = np.minimum(np.maximum(values, self.lower), self.upper)
        self.velocities = np.zeros(values.size)

    def advance(self, command: Sequence[float]) -> np.ndarray:
        """Hold ``command`` [rad/s] for one period; returns the new positions (the plant's own array).

        A non-finite command is treated as zero (hold), so a diverged learner cannot move the arm.
        """
        c, spare = self._command, self._spare
        np.copyto(c, command)
        c[~np.isfinite(c)] = 0.0
        np.minimum(c, self.bound, out=c)
        np.maximum(c, -self.bound, out=c)
        pos, vel = self.positions, self.velocities
        if self.lag > 0.0:
            np.subtract(vel, c, out=spare)  # v0
            pos += c * self.period
            pos += spare * self._carry
            spare *= self._decay
            np.add(spare, c, out=vel)
        else:
            pos += c * self.period
            vel[:] = c
        # At a limit the servo stops: position clamped, outward velocity zeroed.
        low, high = pos < self.lower, pos > self.upper
        if low.any():
            pos[low] = self.lower[low]
            vel[low] = np.maximum(vel[low], 0.0)
        if high.any():
            pos[high] = self.upper[high]
            vel[high] = np.minimum(vel[high], 0.0)
        return pos
