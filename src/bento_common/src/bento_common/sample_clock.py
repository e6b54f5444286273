"""Stamps from a device's sample clock rather than from arrival times.

A sensor that streams at a fixed rate (the Trigno base station, the Myo armband) delivers its samples
in bursts, late by network, radio and scheduling delays that are never negative. So sample k is
stamped t0 + k / rate, with t0 following the lower envelope of (arrival - latency - k / rate) over a
sliding window: the minimum is the best estimate, since a delay only ever makes an anchor later.

t0 moves toward that minimum by a bounded amount per second of *data*, so jitter never makes stamps
jump and a stall cannot save up a jump: quickly (``catch_up_slew``) when data arrived earlier than
predicted, which proves t0 too late, and slowly (``max_slew``, still far above a crystal's drift)
when a whole window arrived late, which a loaded computer can cause as well as a drifting device.
"""

from __future__ import annotations

import collections


class SampleClock:
    """Time of sample k = t0 + k / rate; ``update`` after each arrival, ``time_of`` to stamp."""

    def __init__(self, rate: float, window: float = 5.0, max_slew: float = 0.0005,
                 catch_up_slew: float = 0.02, latency: float = 0.0) -> None:
        if rate <= 0:
            raise ValueError("rate must be positive")
        self.rate = rate
        self.window = window
        self.max_slew = max_slew
        self.catch_up_slew = catch_up_slew
        self.latency = latency
        self.t0: float | None = None
        self._minima: collections.deque[tuple[float, float]] = collections.deque()
        self._last_end = 0
        self.last_residual = 0.0

    def at_rate(self, rate: float) -> SampleClock:
        """A clock with this one's filter at ``rate`` (a new session at another rate), not anchored."""
        return SampleClock(rate, self.window, self.max_slew, self.catch_up_slew, self.latency)

    def reset(self) -> None:
        self.t0 = None
        self._minima.clear()
        self._last_end = 0

    def forget_arrivals(self) -> None:
        """A new stream: keep the time line (t0), judge it only by arrivals from now on."""
        self._minima.clear()

    def time_of(self, index: int) -> float:
        if self.t0 is None:
            raise RuntimeError("the sample clock has no anchor yet")
        return self.t0 + index / self.rate

    def residual(self, end_index: int, arrival: float) -> float:
        """How much later than predicted samples up to ``end_index - 1`` arrived (positive = late)."""
        return arrival - self.latency - self.time_of(end_index)

    def update(self, end_index: int, arrival: float) -> None:
        """Samples up to ``end_index - 1`` have been received at ``arrival``."""
        anchor = arrival - self.latency - end_index / self.rate
        if self.t0 is None:
            self.t0 = anchor
            self._last_end = end_index
        self.last_residual = anchor - self.t0
        minima = self._minima
        while minima and minima[-1][1] >= anchor:
            minima.pop()
        minima.append((arrival, anchor))
        while minima and minima[0][0] < arrival - self.window:
            minima.popleft()
        dt = max(0, end_index - self._last_end) / self.rate
        self._last_end = end_index
        error = minima[0][1] - self.t0
        step = (self.catch_up_slew if error < 0 else self.max_slew) * dt
        self.t0 += min(step, max(-step, error))
