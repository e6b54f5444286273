"""When the bus loop publishes, and how fast it is really running.

Both are kept on the loop's own clock, apart from the loop, so their rules can be tested with a
list of times instead of a running bus.
"""

from __future__ import annotations

import collections
import logging

LOG = logging.getLogger("bento_controller.driver.cycle_timing")

# The loop rate is measured over this window [s].
RATE_WINDOW_S = 1.0


class PublishSchedule:
    """Which bus cycles publish: those scheduled once a publish period has passed.

    Kept on the times the loop scheduled its cycles for (not when they actually woke up), so an
    on-time loop publishes exactly every loop_rate/publish_rate-th cycle however late one of them
    wakes, and a loop slowed down by reply timeouts (which reschedules from "now") still publishes
    at the publish rate as far as its cycles allow; counting cycles would divide the rate too.
    """

    def __init__(self, period: float, loop_period: float):
        self.period = period
        self._early = 0.5 * loop_period  # rounding of the scheduled times: never a whole cycle early
        self._next = float("-inf")

    def due(self, scheduled: float) -> bool:
        if scheduled + self._early < self._next:
            return False
        self._next += self.period
        if self._next <= scheduled:  # fell behind (a stall): restart the schedule, no burst
            self._next = scheduled + self.period
        return True


class RateMeter:
    """Cycles per second over the last :data:`RATE_WINDOW_S`."""

    def __init__(self) -> None:
        self._window: collections.deque[float] = collections.deque()

    def tick(self, now: float) -> None:
        """One full cycle ended at ``now``."""
        self._window.append(now)
        while self._window and now - self._window[0] > RATE_WINDOW_S:
            self._window.popleft()

    @property
    def rate(self) -> float:
        window = self._window
        if len(window) < 2:
            return 0.0
        return (len(window) - 1) / max(window[-1] - window[0], 1e-9)


class StallMeter:
    """Gaps between bus cycles longer than the velocity horizon: times the control loop was stalled.

    A stalled loop (the process stopped, swapped out or starved) refreshes no goal; the VELOCITY
    goals' horizon makes the servos stop on their own, and this makes the gap visible afterwards:
    counted, and logged by the first cycle after it.
    """

    def __init__(self) -> None:
        self.count = 0
        self.longest = 0.0
        self.last = 0.0
        self._previous: float | None = None

    def tick(self, now: float, horizon: float) -> float | None:
        """A cycle started at ``now``; returns the gap since the previous one if it was a stall."""
        previous, self._previous = self._previous, now
        if previous is None or now - previous <= horizon:
            return None
        gap = now - previous
        self.count += 1
        self.last = gap
        self.longest = max(self.longest, gap)
        LOG.warning("the control loop was stalled for %.1f s (no goal written for that long; VELOCITY joints "
                    "stopped on their own within the %.2f s horizon); stall %d", gap, horizon, self.count)
        return gap

    def restart(self) -> None:
        """The loop starts again on purpose (a reconnect): the gap before the next cycle is no stall."""
        self._previous = None
