"""The simulated Bento joints a learner acts on in offline training.

Each learned joint takes a velocity command once per update period and holds it for the period. The
command is clipped to the velocity bound, the joint's velocity follows it with an optional first-order
servo lag, and the angle stays inside the joint limits. Between updates the motion is integrated in
closed form, so one update costs a handful of float operations and no sub-steps.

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

    The state is kept in Python floats: with the three learned joints, scalar arithmetic costs a
    fraction of what numpy's per-call overhead does, and this runs once per learning update.
    """

    def __init__(
        self,
        lower: Sequence[float],
        upper: Sequence[float],
        period: float,
        bound: float,
        lag: float = 0.0,
    ) -> None:
        self.lower = [float(v) for v in lower]
        self.upper = [float(v) for v in upper]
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
        self.positions = [0.0] * n
        self.velocities = [0.0] * n
        self.reset([0.5 * (lo + hi) for lo, hi in zip(self.lower, self.upper)])

    @property
    def position(self) -> np.ndarray:
        """Joint angles [rad] (a copy)."""
        return np.array(self.positions)

    @property
    def velocity(self) -> np.ndarray:
        """Joint velocities [rad/s] (a copy)."""
        return np.array(self.velocities)

    def reset(self, position: Sequence[float]) -> None:
        """Place the joints at ``position`` (clamped to the limits), at rest."""
        values = [float(v) for v in position]
        if len(values) != len(self.lower):
            raise ValueError(f"expected {len(self.lower)} joint positions, got {len(values)}")
        for j, value in enumerate(values):
            self.positions[j] = min(max(value, self.lower[j]), self.upper[j])
            self.velocities[j] = 0.0

    def advance(self, command: Sequence[float]) -> list[float]:
        """Hold ``command`` [rad/s] for one period; returns the new positions (the plant's own list).

        A non-finite command is treated as zero (hold), so a diverged learner cannot move the arm.
        """
        bound, period, lag = self.bound, self.period, self.lag
        pos, vel = self.positions, self.velocities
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
        return pos


class BatchedJointPlant(JointPlant):
    """:class:`JointPlant` for many joints at once (the seeds of a batch times the learned joints), in numpy.

    The same arithmetic in the same order, elementwise, so every joint moves exactly as it does in a
    :class:`JointPlant` of its own; for a few dozen joints one array operation costs less than a Python
    loop over them. ``positions`` is an array, updated in place.
    """

    def __init__(
        self,
        lower: Sequence[float],
        upper: Sequence[float],
        period: float,
        bound: float,
        lag: float = 0.0,
    ) -> None:
        super().__init__(lower, upper, period, bound, lag)
        self._lower = np.array(self.lower)
        self._upper = np.array(self.upper)
        self._command = np.zeros(len(self.lower))
        self._spare = np.zeros(len(self.lower))

    def reset(self, position: Sequence[float]) -> None:
        """Place the joints at ``position`` (clamped to the limits), at rest; new position arrays."""
        values = np.array(position, dtype=float).reshape(-1)
        if values.size != len(self.lower):
            raise ValueError(f"expected {len(self.lower)} joint positions, got {values.size}")
        self.positions = np.minimum(np.maximum(values, self.lower), self.upper)
        self.velocities = np.zeros(values.size)

    def advance(self, command: Sequence[float]) -> np.ndarray:  # type: ignore[override]
        """Hold ``command`` [rad/s] for one period; returns the new positions (the plant's own array)."""
        c, spare = self._command, self._spare
        np.copyto(c, command)
        c[~np.isfinite(c)] = 0.0  # a diverged learner cannot move the arm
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
        low, high = pos < self._lower, pos > self._upper
        if low.any():
            pos[low] = self._lower[low]
            vel[low] = np.maximum(vel[low], 0.0)
        if high.any():
            pos[high] = self._upper[high]
            vel[high] = np.minimum(vel[high], 0.0)
        return pos
