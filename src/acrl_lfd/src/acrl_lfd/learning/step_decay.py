"""The ACRL step-size schedule: step sizes that shrink with the learner's own update count.

Large steps while the policy is far from the demonstration, small ones once its error sits on the floor the
subject's variation leaves, where a constant large step only adds jitter. Update ``n`` (0 for the first)
uses ``step * (f + (1 - f) tau / (tau + n))``: the full step at first, half of the way to the floor
fraction ``f`` after ``tau`` updates. The actor's two steps always follow it, the critic's optionally.
Because the schedule reads only the update count, a batch of seeds in lockstep and each seed alone still
take identical steps; the count is saved with the learner's settings, so a restored learner continues it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from acrl_lfd.learning.group import positive, unit_interval


class StepDecay:
    """The step-size schedule: update ``n`` (0 for the first) takes ``f + (1 - f) tau / (tau + n)`` of the
    learner's step sizes, for the actor always and for the critic if ``critic``.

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
