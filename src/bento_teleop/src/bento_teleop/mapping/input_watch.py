"""The stale-input rule both command loops follow, and what they count of their input for diagnostics.

Input that has not come for ``stale_timeout`` seconds is stale: the EMG loop then commands zero and
restarts its filters from rest, the glove loop stops commanding (the arm holds). One rule, so that the
two mappings cannot drift apart on when the arm stops following its user.
"""

from __future__ import annotations


class InputWatch:
    """When the input last came, whether it is live, and how often it stalled or was refused."""

    def __init__(self, stale_timeout: float) -> None:
        self.stale_timeout = float(stale_timeout)
        self.last_arrival: float | None = None  # [s] arrival time of the last accepted input
        self.live = False
        self.stalls = 0
        self.rejected = 0
        self.last_error = ""

    def arrived(self, now: float) -> None:
        self.last_arrival = float(now)

    def refuse(self, error: Exception) -> None:
        """Count input that was not applied, and keep why for the diagnostics."""
        self.rejected += 1
        self.last_error = str(error)

    def age(self, now: float) -> float | None:
        """Seconds since the last accepted input arrived (None before the first)."""
        return None if self.last_arrival is None else now - self.last_arrival

    def too_old(self, age: float) -> bool:
        return age > self.stale_timeout

    def went_stale(self, now: float) -> bool:
        """Judge the input at ``now``; True when it was live and has just gone stale (a stall)."""
        age = self.age(now)
        live = age is not None and not self.too_old(age)
        stalled = self.live and not live
        if stalled:
            self.stalls += 1
        self.live = live
        return stalled
