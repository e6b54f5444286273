"""The gvf node's logic: update on the fixed period while every signal is fresh, and say how it goes."""

from __future__ import annotations

from collections import deque

from acrl_lfd.prediction.horde_set import PredictionSet
from acrl_lfd.prediction.signals import SignalBoard
from acrl_lfd.staleness import checked_stale_timeout, stale_inputs
from bento_common.diagnostics import OK, STALE, WARN, Status

#: A signal unchanged for longer than this [s] pauses learning, unless the node is told otherwise.
DEFAULT_STALE_TIMEOUT = 0.5


class GvfRunner:
    """A :class:`PredictionSet` fed by a :class:`SignalBoard`, stepped by a timer.

    Args:
        horde: the GVFs; board: the latest signal values (filled by the node's subscribers).
        stale_timeout: a signal that has not changed for this long [s] pauses learning (the arm or a
            sensor stopped); updating resumes with a new episode when it comes back.
    """

    def __init__(self, horde: PredictionSet, board: SignalBoard,
                 stale_timeout: float = DEFAULT_STALE_TIMEOUT) -> None:
        self.horde, self.board = horde, board
        self.stale_timeout = checked_stale_timeout(stale_timeout)
        self.paused_because = "no update yet"
        self._paused = True
        self._durations: deque = deque(maxlen=500)
        self._update_times: deque = deque(maxlen=500)
        self.late = 0  # updates that took longer than the period

    def stale(self, now: float) -> list:
        """Signals the GVFs need that are missing or older than ``stale_timeout``."""
        needed = self.horde.needed()
        missing = self.board.missing(needed)
        return sorted(set(missing) | set(stale_inputs(self.board.stamp, now, self.stale_timeout, needed)))

    def step(self, now: float) -> bool:
        """One timer tick at ``now``: update every GVF, or pause while a signal is stale."""
        stale = self.stale(now)
        if stale:
            if not self._paused:
                self.horde.reset()
            self._paused = True
            self.paused_because = "waiting for " + ", ".join(stale)
            return False
        if self._update_times and now <= self._update_times[-1]:
            return False  # no time has passed (a coarse simulated clock ticked the timer twice)
        self._paused = False
        self.paused_because = ""
        updated = self.horde.update(self.board)
        if updated:
            self._update_times.append(now)
        return updated

    def took(self, seconds: float) -> None:
        """Record how long the last update took (wall clock)."""
        self._durations.append(seconds)
        if seconds > self.horde.spec.update_period:
            self.late += 1

    def status(self, now: float, name: str = "gvf: predictions") -> Status:
        status = Status(name)
        period = self.horde.spec.update_period
        recent = [t for t in self._update_times if t > now - 1.0]
        mean = sum(self._durations) / len(self._durations) if self._durations else 0.0
        status.add("gvfs", len(self.horde.names)).add("updates", self.horde.updates)
        status.add("updates in the last second", len(recent))
        status.add("update period [s]", period).add("mean update [ms]", mean * 1e3)
        status.add("max update [ms]", max(self._durations, default=0.0) * 1e3).add("late updates", self.late)
        status.add("rejected messages", self.board.rejected)
        if self._paused:
            return status.set(STALE, self.paused_because)
        if mean > period:
            return status.set(
                WARN, f"an update takes {mean * 1e3:.1f} ms, over the {period * 1e3:.0f} ms period"
            )
        return status.set(OK, f"{len(self.horde.names)} GVFs updating")
