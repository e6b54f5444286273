"""The simulated Bento joints a learner acts on in offline training.

Each learned joint takes a velocity command once per update period and holds it for the period. The
command is clipped to the velocity bound, the joint's velocity follows it with an optional first-order
servo lag, and the angle stays inside the joint limits. Between updates the motion is integrated in
closed form, so one update costs a handful of float operations per joint and no sub-steps.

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
    every joint moves on its own, exactly as it would in a plant of its own. The state is kept in Python
    floats, joint by joint: for the few dozen joints of a batch, scalar arithmetic costs less than numpy's
    per-call overhead, and this runs once per learning update. ``positions`` and ``velocities`` are
    arrays, rewritten in place by :meth:`advance` (read them; :meth:`reset` sets them).
    """

    def __init__(
        self,
        lower: Sequence[float],
        upper: Sequence[float],
        period: float,
        bound: float,
        lag: float = 0.0,
    ) -> None:
        self.lower = [float(v) for v in np.asarray(lower, dtype=np.float64).reshape(-1)]
        self.upper = [float(v) for v in np.asarray(upper, dtype=np.float64).reshape(-1)]
        if len(self.lower) != len(self.upper) or not all(hi > lo for lo, hi in zip(self.lower, self.upper)):
            raise ValueError("joint limits must be parallel sequences with upper > lower")
        if not (period > 0 and bound > 0 and lag >= 0):
            raise ValueError("period and bound must be > 0 and lag >= 0")
        self.period = float(period)
        self.bound = float(bound)
        self.lag = float(lag)
        self._decay = math.exp(-self.period / self.lag) if self.lag > 0 else 0.0
        self._carry = self.lag * (1.0 - self._decay)
        n = len(self.lower)
        self._pos = [0.0] * n
        self._vel = [0.0] * n
        self.positions = np.zeros(n)
        self.velocities = np.zeros(n)
        self.reset([0.5 * (lo + hi) for lo, hi in zip(self.lower, self.upper)])

    def reset(self, position: Sequence[float]) -> None:
        """Place the joints at ``position`` (clamped to the limits), at rest; new position arrays."""
        values = [float(v) for v in np.asarray(position, dtype=np.float64).reshape(-1)]
        if len(values) != len(self.lower):
            raise ValueError(f"expected {len(self.lower)} joint positions, got {len(values)}")
        self._pos = [min(max(v, lo), hi) for v, lo, hi in zip(values, self.lower, self.upper)]
        self._vel = [0.0] * len(values)
        self.positions = np.array(self._pos)
        self.velocities = np.zeros(len(values))

    def advance(self, command: Sequence[float]) -> np.ndarray:
        """Hold ``command`` [rad/s] for one period; returns the new positions (the plant's own array).

        A non-finite command is treated as zero (hold), so a diverged learner cannot move the arm.
        """
        bound, period, lag = self.bound, self.period, self.lag
        pos, vel = self._pos, self._vel
        for j in range(len(pos)):
            c = float(command[j])
            if c != c or c in (math.inf, -math.inf):
                c = 0.0
            elif c > bound:
                c = bound
            elif c < -bound:
                c = -bound
            if lag > 0.0:
                v0 = vel[j] - c
                p = pos[j] + c * period + v0 * self._carry
                v = c + v0 * self._decay
            else:
                p = pos[j] + c * period
                v = c
            # At a limit the servo stops: position clamped, outward velocity zeroed.
            if p < self.lower[j]:
                p = self.lower[j]
                v = max(v, 0.0)
            elif p > self.upper[j]:
                p = self.upper[j]
                v = min(v, 0.0)
            pos[j] = p
            vel[j] = v
        self.positions[:] = pos
        self.velocities[:] = vel
        return self.positions
