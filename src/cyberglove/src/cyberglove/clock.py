"""Glove time to local time: stamps that keep the glove's own sample spacing.

The reading side stamps each sample on its monotonic clock (``glove_time``); the receiver sees it
later by a varying network and scheduling delay. The offset ``local - glove`` is estimated as the
smallest seen (the least-delayed sample is the truest), allowed to creep up by ``drift`` seconds
per second so that two clocks running at slightly different rates stay matched.
"""

from __future__ import annotations


class ClockMapper:
    def __init__(self, drift: float = 1e-4, max_jump: float = 1.0) -> None:
        self.drift = drift
        self.max_jump = max_jump  # [s] an offset this far off means the other clock restarted
        self.offset: float | None = None
        self._last_glove = 0.0

    def reset(self) -> None:
        self.offset = None

    def stamp(self, glove_time: float, local_time: float) -> float:
        """The local time at which the sample at ``glove_time`` was taken, as best known now."""
        seen = local_time - glove_time
        if self.offset is None or abs(seen - self.offset) > self.max_jump or glove_time < self._last_glove:
            self.offset = seen
        else:
            crept = self.offset + self.drift * max(0.0, glove_time - self._last_glove)
            self.offset = min(crept, seen)
        self._last_glove = glove_time
        return glove_time + self.offset
