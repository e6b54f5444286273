"""The vision node's health: frame rate in and out, processing time, how stale the camera is."""

from __future__ import annotations

from collections import deque

from bento_common.diagnostics import ERROR, OK, STALE, WARN, Status


class FrameMonitor:
    """Counts frames and their processing times over a sliding window of wall-clock time.

    Args:
        window: seconds of history the rates and times are computed over.
        budget: processing time per frame above which the node cannot keep up [s].
    """

    def __init__(self, window: float = 5.0, budget: float = 0.02) -> None:
        self.window, self.budget = float(window), float(budget)
        self._received: deque = deque()
        self._processed: deque = deque()  # (time, seconds)
        self.errors = 0
        self.last_error = ""
        self.total_received = 0
        self.total_processed = 0

    def received(self, now: float) -> None:
        self._received.append(now)
        self.total_received += 1

    def processed(self, now: float, seconds: float) -> None:
        self._processed.append((now, seconds))
        self.total_processed += 1

    def failed(self, message: str) -> None:
        self.errors += 1
        self.last_error = message

    def _trim(self, now: float) -> None:
        while self._received and self._received[0] < now - self.window:
            self._received.popleft()
        while self._processed and self._processed[0][0] < now - self.window:
            self._processed.popleft()

    def status(self, now: float, name: str = "vision_features: camera", hardware_id: str = "") -> Status:
        self._trim(now)
        status = Status(name, hardware_id=hardware_id)
        rate_in = len(self._received) / self.window
        rate_out = len(self._processed) / self.window
        times = [s for _, s in self._processed]
        mean = sum(times) / len(times) if times else 0.0
        status.add("frames in [Hz]", rate_in).add("frames processed [Hz]", rate_out)
        status.add("mean processing [ms]", mean * 1e3)
        status.add("max processing [ms]", max(times, default=0.0) * 1e3)
        status.add("frames received", self.total_received).add("bad frames", self.errors)
        if self.total_received == 0:
            return status.set(STALE, "no camera frame yet")
        if not self._received:
            status.escalate(STALE, f"no camera frame for over {self.window:.0f} s")
        if self.errors and self.last_error:
            status.add("last error", self.last_error)
            if not self._processed:
                status.escalate(ERROR, f"every recent frame rejected: {self.last_error}")
        if mean > self.budget:
            status.escalate(WARN, f"processing takes {mean * 1e3:.1f} ms a frame, over the "
                                  f"{self.budget * 1e3:.0f} ms budget: raise ~downscale or ~skip")
        if status.level == OK:
            status.message = f"{rate_out:.1f} frames/s processed"
        return status
