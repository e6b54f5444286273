"""What the emulated glove measures: a hand's 18 or 22 joint angles over time, in radians.

- ``SyntheticHand``: the hand closes and opens and the wrist flexes and extends, smoothly and
  periodically, as in a bicep-curl demonstration.
- ``RecordedHand``: angles from a CSV file (a ``time`` column in seconds, then a column per ``G_*``
  joint in radians), interpolated and looped; joints the file lacks stay at 0.
- ``HeldHand``: fixed angles, set at run time (by hand, by a test, or streamed by a virtual subject to
  glove_sim's ``~hand`` topic, so a synthesized demonstration goes through the real glove, server and
  client path).

A hand is any object with ``names`` and ``angles(t)``; a consumer of the glove that has angles of its
own builds a ``RecordedHand`` or drives a ``HeldHand``: the emulator imports nothing that uses it.
"""

from __future__ import annotations

import bisect
import csv
import math
import threading
from typing import Mapping, Sequence


class SyntheticHand:
    def __init__(self, names: Sequence[str], period: float = 4.0, wrist_period: float = 6.0,
                 finger_range: Sequence[float] = (0.1, 1.3), wrist_range: Sequence[float] = (-0.6, 0.6),
                 thumb_range: Sequence[float] = (0.0, 0.6)) -> None:
        if period <= 0 or wrist_period <= 0:
            raise ValueError("synthetic hand periods must be positive")
        self.names = list(names)
        self.period, self.wrist_period = period, wrist_period
        self.finger_range, self.wrist_range, self.thumb_range = finger_range, wrist_range, thumb_range

    def angles(self, t: float) -> list[float]:
        closure = 0.5 - 0.5 * math.cos(2.0 * math.pi * t / self.period)
        wrist = 0.5 - 0.5 * math.cos(2.0 * math.pi * t / self.wrist_period)
        out = []
        for name in self.names:
            if name == "G_WristPitch":
                lo, hi = self.wrist_range
                out.append(lo + (hi - lo) * wrist)
            elif name.startswith("G_Thumb"):
                lo, hi = self.thumb_range
                out.append(lo + (hi - lo) * closure)
            elif name.endswith(("MPJ", "PIJ", "DIJ")):
                lo, hi = self.finger_range
                out.append(lo + (hi - lo) * closure)
            else:
                out.append(0.0)
        return out


class RecordedHand:
    def __init__(self, names: Sequence[str], times: Sequence[float], columns: Mapping[str, Sequence[float]]):
        if len(times) < 2 or any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("a recorded hand needs at least 2 samples with increasing times")
        self.names = list(names)
        self.times = list(times)
        self.columns = {n: list(columns[n]) for n in names if n in columns}
        self.length = self.times[-1] - self.times[0]

    @classmethod
    def from_csv(cls, path: str, names: Sequence[str]) -> RecordedHand:
        with open(path, newline="") as stream:
            rows = list(csv.DictReader(stream))
        if not rows or "time" not in rows[0]:
            raise ValueError(f"{path}: needs a header row with a 'time' column and G_* columns")
        known = [n for n in names if n in rows[0]]
        if not known:
            raise ValueError(f"{path}: no column names a glove joint ({', '.join(names[:3])}, ...)")
        try:
            times = [float(r["time"]) for r in rows]
            columns = {n: [float(r[n]) for r in rows] for n in known}
        except (TypeError, ValueError) as error:
            raise ValueError(f"{path}: every value must be a number: {error}") from None
        return cls(names, times, columns)

    def angles(self, t: float) -> list[float]:
        local = self.times[0] + (t % self.length)
        i = min(max(bisect.bisect_right(self.times, local), 1), len(self.times) - 1)
        t0, t1 = self.times[i - 1], self.times[i]
        w = (local - t0) / (t1 - t0)
        out = []
        for name in self.names:
            col = self.columns.get(name)
            out.append(0.0 if col is None else col[i - 1] + (col[i] - col[i - 1]) * w)
        return out


class HeldHand:
    def __init__(self, names: Sequence[str], angles: Sequence[float] = ()) -> None:
        self.names = list(names)
        self._lock = threading.Lock()
        self._angles: dict[str, float] = dict(zip(self.names, angles or [0.0] * len(self.names)))

    def set(self, angles: Mapping[str, float]) -> None:
        unknown = sorted(set(angles) - set(self.names))
        if unknown:
            raise ValueError(f"not joints of this glove: {', '.join(unknown)}")
        with self._lock:
            self._angles.update(angles)

    def angles(self, t: float) -> list[float]:
        with self._lock:
            return [self._angles[n] for n in self.names]
