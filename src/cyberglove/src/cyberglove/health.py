"""The cyberglove node's diagnostics: what a researcher checks before trusting a recording.

Rules: no glove data yet or for ``stale_timeout`` is an ERROR (STALE once it had data); a rate
below 80 % of the expected is a WARN; recent sample errors or gaps in the record sequence are a WARN.
"""

from __future__ import annotations

import collections

from bento_common.diagnostics import ERROR, OK, STALE, WARN, Status
from cyberglove.sample import CONDITION_NAMES, GLOVE_OK


class StreamHealth:
    def __init__(self, name: str, hardware_id: str, expected_rate: float, stale_timeout: float,
                 window: float = 2.0) -> None:
        self.name, self.hardware_id = name, hardware_id
        self.expected_rate, self.stale_timeout, self.window = expected_rate, stale_timeout, window
        self._arrivals: collections.deque[float] = collections.deque()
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
        for key, text in (("sample_errors", "sample errors"), ("missing", "records missing"),
                          ("corrupt", "corrupted records")):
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
