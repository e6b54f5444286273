"""A text progress bar on stderr for long training runs (no extra dependency).

On a terminal it redraws one line; when stderr is a file or a pipe (CI logs) it prints a line every
10 % instead, so logs stay readable.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressBar:
    def __init__(
        self, total: int, label: str = "", stream: TextIO | None = None, enabled: bool = True, width: int = 30
    ) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.width = width
        self.done = 0
        self.started = time.time()
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_decile = -1
        self._last_draw = 0.0

    def update(self, amount: int) -> None:
        self.done = min(self.total, self.done + int(amount))
        if not self.enabled:
            return
        now = time.time()
        fraction = self.done / self.total
        if self._tty:
            if now - self._last_draw < 0.1 and self.done < self.total:
                return
            self._last_draw = now
            filled = round(self.width * fraction)
            bar = "#" * filled + "." * (self.width - filled)
            self.stream.write(f"\r{self.label} [{bar}] {int(100 * fraction):3d}% {self._eta(now, fraction)}")
            self.stream.flush()
        else:
            decile = int(10 * fraction)
            if decile > self._last_decile:
                self._last_decile = decile
                self.stream.write(f"{self.label} {10 * decile:3d}% {self._eta(now, fraction)}\n")
                self.stream.flush()

    def _eta(self, now: float, fraction: float) -> str:
        elapsed = now - self.started
        if fraction <= 0:
            return f"{elapsed:.0f}s"
        if fraction >= 1:
            return f"{elapsed:.1f}s"
        return f"{elapsed:.0f}s, ~{elapsed * (1 - fraction) / fraction:.0f}s left"

    def close(self) -> None:
        if self.enabled and self._tty:
            self.stream.write("\n")
            self.stream.flush()
