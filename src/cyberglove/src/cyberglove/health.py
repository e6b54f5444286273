"""The cyberglove node's diagnostics: what a researcher checks before trusting a recording.

Rules: no glove data yet or for ``stale_timeout`` is an ERROR (STALE once it had data); a rate
below 80 % of the expected is a WARN; sample errors within the last ``error_window`` or gaps in the
record sequence are a WARN. A sample error is no change of the glove's condition: it is counted, logged
at most once per ``error_window`` (:meth:`StreamHealth.condition_changed`), and the good sample after
it is no recovery to announce, so a stream of sample errors neither floods the log nor flips the
diagnostics between WARN and OK.
"""

from __future__ import annotations

import collections

from bento_common.diagnostics import ERROR, OK, STALE, WARN, Status
from cyberglove.sample import CONDITION_NAMES, GLOVE_OK, SAMPLE_ERROR


class StreamHealth:
    def __init__(self, name: str, hardware_id: str, expected_rate: float, stale_timeout: float,
                 window: float = 2.0, error_window: float = 10.0) -> None:
        self.name, self.hardware_id = name, hardware_id
        self.expected_rate, self.stale_timeout, self.window = expected_rate, stale_timeout, window
        self.error_window = error_window  # [s] sample errors warn this long; logged at most this often
        self._arrivals: collections.deque[float] = collections.deque()
        self._errors: collections.deque[float] = collections.deque()  # sample errors of the error window
        self._errors_unlogged = 0
        self._error_logged: float | None = None
        self.connected = False
        self.link_text = "not connected yet"
        self.condition: int | None = None
        self.condition_text = ""
        self.session = ""
        self.counts: dict[str, int] = {}
        self.clock_offset: float | None = None  # [s] local time minus glove time, as the stamps use it
        self._reported: dict[str, int] = {}

    def sample(self, now: float) -> None:
        self._arrivals.append(now)

    def condition_changed(self, condition: int, text: str, now: float) -> tuple[bool, str | None]:
        """Take the glove's condition: (whether it changed, the line to log or None).

        A sample error is named and logged at once, then at most once per ``error_window`` with the
        count since; it leaves the condition as it was, so the good sample after it changes nothing.
        """
        if condition == SAMPLE_ERROR:
            self._errors.append(now)
            self._errors_unlogged += 1
            if self._error_logged is not None and now - self._error_logged < self.error_window:
                return False, None
            count, self._errors_unlogged = self._errors_unlogged, 0
            first = self._error_logged is None
            self._error_logged = now
            if first:
                return False, (f"glove sample error: {text} (further ones are counted and logged at most "
                               f"every {self.error_window:g} s)")
            return False, f"glove sample errors: {count} in the last {self.error_window:g} s or so: {text}"
        previous = self.condition
        self.condition, self.condition_text = condition, text
        if condition == previous:
            return False, None
        return True, f"glove {CONDITION_NAMES.get(condition, '?')}: {text}"

    def recent_errors(self, now: float) -> int:
        while self._errors and self._errors[0] < now - self.error_window:
            self._errors.popleft()
        return len(self._errors)

    def rate(self, now: float) -> float:
        while self._arrivals and self._arrivals[0] < now - self.window:
            self._arrivals.popleft()
        if len(self._arrivals) < 2:
            return 0.0
        return (len(self._arrivals) - 1) / max(self._arrivals[-1] - self._arrivals[0], 1e-9)

    def statuses(self, now: float) -> list[Status]:
        rate = self.rate(now)
        last = self._arrivals[-1] if self._arrivals else None
        problems = []  # (level, text): every reason is named, the worst first
        if last is None or now - last > self.stale_timeout:
            if not self.connected:
                problems.append((ERROR, f"no glove data: {self.link_text}"))
            elif self.condition not in (None, GLOVE_OK):
                problems.append((ERROR, f"no glove data: {CONDITION_NAMES.get(self.condition, '?')}: "
                                        f"{self.condition_text}"))
            elif last is None:
                problems.append((ERROR, "connected, no glove data yet"))
            else:
                problems.append((STALE, f"no glove data for {now - last:.1f} s"))
        elif rate < 0.8 * self.expected_rate:
            problems.append((WARN, f"rate {rate:.1f} Hz, expected {self.expected_rate:g} Hz"))
        errors = self.recent_errors(now)
        if errors:
            problems.append((WARN, f"{errors} sample errors in the last {self.error_window:g} s"))
        for key, text in (("missing", "records missing"), ("corrupt", "corrupted records")):
            new = self.counts.get(key, 0) - self._reported.get(key, 0)
            if new > 0:
                problems.append((WARN, f"{new} {text} since the last report"))
        self._reported = dict(self.counts)
        problems.sort(key=lambda p: -p[0])
        status = Status(self.name, OK, f"streaming at {rate:.1f} Hz", self.hardware_id)
        if problems:
            status.set(problems[0][0], "; ".join(text for _, text in problems))
        status.add("rate [Hz]", rate)
        status.add("expected rate [Hz]", self.expected_rate)
        status.add("link", self.link_text)
        status.add("session", self.session or "-")
        status.add("clock offset [s]", "-" if self.clock_offset is None else f"{self.clock_offset:.6f}")
        status.add("glove", CONDITION_NAMES.get(self.condition, "unknown") if self.condition is not None
                   else "unknown")
        for key in sorted(self.counts):
            status.add(key, self.counts[key])
        return [status]
