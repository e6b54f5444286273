"""The limit guard: no policy, learning or deployed, can hold a joint against its limit.

A velocity-commanded joint at a limit does not move whatever outward velocity it is given, so every
outward action has the same outcome there. A Gaussian policy whose mean has run outward of the limit
(and whose deviation is small beside that distance) then samples only outward actions: the TD errors are
uncorrelated with the actions, nothing pulls the mean back, and the joint stays pinned (the study-2
drift, docs/results.md). The guard is the safety rule that breaks this:

* an outward command at a limit is not passed on (the joint rests at the limit; nothing strains
  against the stop);
* once a joint has been pushed against a limit for ``dwell`` seconds without a pause, the guard takes
  over and moves it back toward the middle of its range at ``retreat_speed`` until it is
  ``retreat_distance`` inside the limit; then the policy has the joint again.

Inside the range, and at a limit while the policy asks for an inward (or no) move, the command passes
unchanged, so a policy that never pushes against a limit never sees the guard. :meth:`LimitGuard.apply`
says which joints the guard drove (``taken``): a learner is told the action actually taken there
(``ACRLGroup.hold``), which is what teaches its mean that moving inward pays.

The same object guards offline training, the online learner and deployment: build it with
:meth:`LimitGuard.from_config` from ``lfd.yaml``'s ``plant`` section and the joint limits, and pass every
velocity command through :meth:`LimitGuard.apply` with the joints' measured positions.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np


class LimitGuard:
    """Per joint: the time it has been pushed against a limit, and whether the guard is moving it back.

    Args:
        lower, upper: joint limits [rad], one per joint.
        period: seconds between two calls of :meth:`apply` (one update).
        margin: a joint this close to a limit [rad] is at the limit.
        dwell: seconds of pushing against a limit before the guard takes the joint back.
        retreat_speed: speed of the guard's move back [rad/s].
        retreat_distance: how far inside the limit the guard moves the joint [rad].
        enabled: False keeps only the bookkeeping (``at_limit``): commands pass unchanged, non-finite ones
            as zero (to measure what an unguarded policy does).
    """

    def __init__(
        self,
        lower: Sequence[float],
        upper: Sequence[float],
        period: float,
        margin: float,
        dwell: float,
        retreat_speed: float,
        retreat_distance: float,
        enabled: bool = True,
    ) -> None:
        self.lower = np.array(lower, dtype=np.float64).reshape(-1)
        self.upper = np.array(upper, dtype=np.float64).reshape(-1)
        if self.lower.shape != self.upper.shape or not np.all(self.upper > self.lower):
            raise ValueError("joint limits must be parallel sequences with upper > lower")
        values = {"period": period, "margin": margin, "dwell": dwell, "retreat_speed": retreat_speed,
                  "retreat_distance": retreat_distance}
        for name, value in values.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number above 0, got {value!r}")
        if np.any(2.0 * (margin + retreat_distance) >= self.upper - self.lower):
            raise ValueError("margin + retreat_distance must be less than half of every joint's range")
        self.period = float(period)
        self.margin = float(margin)
        self.dwell = float(dwell)
        self.retreat_speed = float(retreat_speed)
        self.retreat_distance = float(retreat_distance)
        self.enabled = bool(enabled)
        self._lower, self._upper = self.lower.tolist(), self.upper.tolist()
        self._dwell_steps = max(1, math.ceil(self.dwell / self.period - 1e-9))
        n = self.lower.size
        self.pushing = np.zeros(n, dtype=np.int64)  # consecutive updates pushed against a limit
        self.retreating = np.zeros(n)  # 0, or the direction of the guard's move back (+1 up, -1 down)
        self.taken = np.zeros(n, dtype=bool)  # the joints the guard drove at the last apply()
        self.at_limit = np.zeros(n, dtype=bool)  # the joints at a limit at the last apply()

    @classmethod
    def from_config(
        cls, plant: Mapping[str, Any], lower: Sequence[float], upper: Sequence[float]
    ) -> LimitGuard:
        """From ``lfd.yaml``'s ``plant`` section (``update_period`` and ``limit_guard``) and the limits."""
        guard = plant["limit_guard"]
        return cls(lower, upper, float(plant["update_period"]), float(guard["margin"]), float(guard["dwell"]),
                   float(guard["retreat_speed"]), float(guard["retreat_distance"]), bool(guard["enabled"]))

    @classmethod
    def for_policy(cls, policy: Any, plant: Mapping[str, Any] | None = None) -> LimitGuard:
        """The guard of a stored policy's joints (its ``joint_limits``), for deployment and online learning.

        ``plant`` is an ``lfd.yaml`` ``plant`` section; by default the one the policy was trained with, or
        the package's own for a policy written before the guard existed.
        """
        if plant is None:
            plant = policy.metadata["config"]["plant"]
        if "limit_guard" not in plant:
            from acrl_lfd.config import load_config  # the package's defaults

            plant = dict(plant, limit_guard=load_config("lfd.yaml")["plant"]["limit_guard"])
        limits = [policy.metadata["joint_limits"][joint] for joint in policy.joints]
        return cls.from_config(plant, [lo for lo, _ in limits], [hi for _, hi in limits])

    @property
    def joints(self) -> int:
        return int(self.lower.size)

    def reset(self) -> None:
        """Forget the history (a new episode, or the joints were moved by something else)."""
        self.pushing[:] = 0
        self.retreating[:] = 0.0
        self.taken[:] = False
        self.at_limit[:] = False

    def apply(self, positions: Sequence[float], commands: Sequence[float]) -> np.ndarray:
        """The velocities [rad/s] to send for ``commands`` at the joints' measured ``positions``.

        A non-finite command is passed on as zero. After the call, ``taken`` marks the joints whose
        velocity the guard chose (its move back) and ``at_limit`` those within ``margin`` of a limit.
        Written per joint in Python floats: with a few joints that is cheaper than numpy's calls, and it
        runs at every update of every training run.
        """
        n = self.lower.size
        if len(positions) != n or len(commands) != n:
            raise ValueError(f"expected {n} positions and commands, got {len(positions)} and {len(commands)}")
        out = np.empty(n)
        margin, inner = self.margin, self.margin + self.retreat_distance
        for j in range(n):
            p, c = float(positions[j]), float(commands[j])
            if not math.isfinite(p):
                raise ValueError("joint positions must be finite")
            if not math.isfinite(c):
                c = 0.0
            hi, lo = self._upper[j], self._lower[j]
            up, down = p >= hi - margin, p <= lo + margin
            self.at_limit[j] = up or down
            direction = self.retreating[j]
            if direction != 0.0 and lo + inner <= p <= hi - inner:
                direction = 0.0  # the move back ends retreat_distance inside the limit
            if (up and c > 0.0) or (down and c < 0.0):
                c = 0.0  # nothing strains against a stop
                self.pushing[j] += 1
                if self.enabled and self.pushing[j] >= self._dwell_steps and direction == 0.0:
                    direction = -1.0 if up else 1.0
                    self.pushing[j] = 0
            else:
                self.pushing[j] = 0
            if not self.enabled:
                out[j] = float(commands[j]) if math.isfinite(float(commands[j])) else 0.0
                continue
            self.retreating[j] = direction
            self.taken[j] = direction != 0.0
            out[j] = direction * self.retreat_speed if direction != 0.0 else c
        return out


def at_limit_fraction(
    angles: np.ndarray, lower: Sequence[float], upper: Sequence[float], margin: float
) -> np.ndarray:
    """Per joint, the fraction of the rows of ``angles`` (steps, joints) within ``margin`` of a limit."""
    angles = np.asarray(angles, dtype=np.float64)
    if angles.shape[0] == 0:
        return np.zeros(angles.shape[1:])
    near = (angles >= np.asarray(upper) - margin) | (angles <= np.asarray(lower) + margin)
    return near.mean(axis=0)


class GuardedCommand:
    """The one way a policy's actions become joint velocities: bounded, then through the :class:`LimitGuard`.

    ``learners`` (an ``ACRLGroup`` that learns) are told the action the joints actually took wherever the
    guard drove them (``hold``), for as long as it does; frozen policies (deployment, held-out scoring) pass
    ``learners=None``.
    """

    def __init__(self, guard: LimitGuard, bound: float, learners: Any = None) -> None:
        if not bound > 0:
            raise ValueError("bound must be > 0")
        self.guard = guard
        self.bound = float(bound)
        self.learners = learners
        self._held_by_guard = False

    def reset(self) -> None:
        """A new episode: the guard forgets its history, and the learners keep their own samples again."""
        self.guard.reset()
        self._held_by_guard = False

    def __call__(self, positions: Sequence[float], actions: Sequence[float]) -> np.ndarray:
        """Velocities [rad/s] for the held ``actions`` at the joints' measured ``positions``."""
        bound = self.bound
        bounded = [min(max(a, -bound), bound) if math.isfinite(a) else 0.0 for a in map(float, actions)]
        command = self.guard.apply(positions, bounded)
        taken = self.guard.taken
        if self.learners is not None and (self._held_by_guard or taken.any()):
            # the learner's own sample where the guard left the joint alone, the guard's move where it did not
            self.learners.hold(np.where(taken, command, np.asarray(actions, dtype=np.float64)))
            self._held_by_guard = bool(taken.any())
        return command
