"""Data-port decoding and sample accounting.

The data ports carry no headers, counters or checksums: alignment is kept only by splitting the byte
stream on whole samples, and loss can only be seen against time. So every sample is counted, each
stream keeps a global sample index across reconnections, and time comes from that index anchored
to arrival times rather than from the arrival times themselves.
"""

from __future__ import annotations

import math

import numpy as np

from bento_common.sample_clock import SampleClock
from delsys_trigno.protocol import BYTES_PER_VALUE

# Smallest non-zero magnitude a real sample can have; float32 read at the wrong byte offset gives
# values spread over the whole exponent range, in nearly every read some far below this (the values
# far above the sensor's range are rejected as out of range, see `out_of_range`).
TINY_MAGNITUDE = 1e-30
# Late reads arriving this many times faster than the sample rate are a backlog catching up.
CATCH_UP_FACTOR = 1.5
# Longest a catching-up backlog is held [s]; a real one catches up in a fraction of this.
MAX_HOLD = 5.0


class SampleFramer:
    """Turns arbitrary byte chunks into whole samples (rows of `channels` float32) and keeps the rest."""

    def __init__(self, channels: int, byteorder: str = "<") -> None:
        if channels <= 0:
            raise ValueError("channels must be positive")
        self.channels = channels
        self.sample_bytes = channels * BYTES_PER_VALUE
        self._dtype = np.dtype(byteorder + "f4")
        self._buffer = bytearray()
        self.samples = 0
        self.bytes_received = 0

    @property
    def partial_bytes(self) -> int:
        return len(self._buffer)

    def feed(self, data: bytes) -> np.ndarray:
        """Add bytes; return the complete samples, shape (n, channels), float32 in native order."""
        self.bytes_received += len(data)
        self._buffer.extend(data)
        n = len(self._buffer) // self.sample_bytes
        if n == 0:
            return np.empty((0, self.channels), dtype=np.float32)
        used = n * self.sample_bytes
        rows = np.frombuffer(bytes(self._buffer[:used]), dtype=self._dtype).reshape(n, self.channels)
        del self._buffer[:used]
        self.samples += n
        return rows.astype(np.float32)

    def reset(self) -> int:
        """Forget a partial sample (the connection ended inside it); return how many bytes were dropped."""
        dropped = len(self._buffer)
        self._buffer.clear()
        return dropped


def count_implausible(rows: np.ndarray) -> int:
    """Rows holding a value no float from a sensor is: non-finite or absurdly tiny (misaligned bytes)."""
    if rows.size == 0:
        return 0
    magnitude = np.abs(rows)
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(rows) | ((magnitude < TINY_MAGNITUDE) & (magnitude > 0))
    return int(np.count_nonzero(bad.any(axis=1)))


def out_of_range(rows: np.ndarray, limit: float) -> tuple[int, np.ndarray]:
    """Rows holding a finite value beyond +-`limit` (the sensor's range), and per channel how many."""
    channels = rows.shape[1] if rows.ndim == 2 else 0
    if rows.size == 0:
        return 0, np.zeros(channels, dtype=int)
    with np.errstate(invalid="ignore"):
        beyond = np.isfinite(rows) & (np.abs(rows) > limit)
    return int(np.count_nonzero(beyond.any(axis=1))), np.count_nonzero(beyond, axis=0)


class StreamTracker:
    """Global sample index, loss accounting and stamps for one data stream across reconnections.

    Reads that arrive later than predicted by more than `gap_threshold` are held back. While they
    arrive faster than real time, they are a backlog being delivered (after a network stall, or from
    a sender that fell behind) and are released without a gap once the stream has caught up. If the
    stream stays late at its nominal pace for `gap_confirm` seconds, the server never sent those
    frames, and the held reads are released after a gap of that many whole frames (how the server
    loses data). Holding first means no sample is published with an index it has to give up later.
    The first reads of a new session are held for `gap_confirm` as well, to place the session on
    the frames of the earlier ones (see `_session_gap`).
    """

    def __init__(
        self,
        rate: float,
        samples_per_frame: int,
        gap_threshold: float,
        clock_window: float,
        max_slew: float,
        latency: float,
        gap_confirm: float,
        catch_up_slew: float,
    ) -> None:
        self.samples_per_frame = samples_per_frame
        self.gap_threshold = gap_threshold
        self.gap_confirm = gap_confirm
        self.clock = SampleClock(rate, clock_window, max_slew, catch_up_slew, latency)
        self.next_index = 0
        self.received = 0
        self.dropped = 0
        self.gaps = 0
        self._new_session = True
        self._held: list[tuple[int, float]] = []
        self._late = 0.0

    @property
    def rate(self) -> float:
        return self.clock.rate

    @property
    def held(self) -> int:
        return sum(n for n, _ in self._held)

    def set_rate(self, rate: float, samples_per_frame: int) -> None:
        """A new session may run at a different rate: keep the time line, restart the anchor."""
        if rate != self.clock.rate:
            self.clock = self.clock.at_rate(rate)
        self.samples_per_frame = samples_per_frame

    def new_session(self) -> None:
        """Streaming (re)started: the server's own count starts again at zero."""
        self._new_session = True

    def push(self, count: int, arrival: float) -> list[tuple[int, int]]:
        """Account for a read of `count` samples at `arrival`.

        Returns (global first index, samples missed just before) for each read released now, oldest
        first; a read may be held and released by a later call (or by `flush`).
        """
        if count <= 0:
            return []
        clock = self.clock
        if clock.t0 is None:
            return [self._release_first(count, arrival)]
        self._held.append((count, arrival))
        if self._new_session:
            if arrival - self._held[0][1] < self.gap_confirm:
                return []
            return self._release(self._session_gap())
        late = clock.residual(self.next_index + self.held, arrival)
        # Delays only ever add to a read's lateness: the least late of the held reads measures the gap.
        self._late = late if len(self._held) == 1 else min(self._late, late)
        if late <= self.gap_threshold:
            return self._release(0)
        span = arrival - self._held[0][1]
        if span < self.gap_confirm or (span < MAX_HOLD and self._catching_up(span)):
            return []
        return self._release(self._missing(self._late))

    def _catching_up(self, span: float) -> bool:
        """Late reads arriving faster than real time are a backlog being delivered, not a gap.

        Lost frames leave the stream late but at its nominal pace; a backlog (from a network, or a
        sender that fell behind) arrives faster until it has caught up.
        """
        after_first = self.held - self._held[0][0]
        return after_first > CATCH_UP_FACTOR * span * self.clock.rate + self.samples_per_frame

    def flush(self) -> list[tuple[int, int]]:
        """Release held reads (the session ends): still late means frames were lost."""
        if not self._held:
            return []
        if self._new_session:
            return self._release(self._session_gap())
        return self._release(self._missing(self._late) if self._late > self.gap_threshold else 0)

    def _missing(self, late: float) -> int:
        return round(late * self.clock.rate / self.samples_per_frame) * self.samples_per_frame

    def _release_first(self, count: int, arrival: float) -> tuple[int, int]:
        """The very first read: it anchors the clock, and its first sample is index 0 (or goes on)."""
        first = self.next_index
        self._new_session = False
        self.next_index = first + count
        self.received += count
        self.clock.update(self.next_index, arrival)
        return first, 0

    def _session_gap(self) -> int:
        """Samples lost between the last session and the held first reads of the new one.

        The base station acquires frames on its own clock whether or not anyone is connected, and a
        session starts with a whole frame, so the new session's first sample is the first of a frame
        on the grid that sample 0 started. Arrival times say which frame only up to the delays of
        the network and the computer, which are never negative: of the reads held since the session
        started (for `gap_confirm`), the one that came soonest after its frame places the session,
        rounded to the nearest frame. A session cut inside a frame loses the rest of that frame.
        """
        self._new_session = False
        clock = self.clock
        spf = self.samples_per_frame
        end = 0
        soonest = math.inf
        for count, arrival in self._held:
            end += count
            soonest = min(soonest, (arrival - clock.latency - clock.t0) * clock.rate - end)
        first = max(spf * round(soonest / spf), spf * math.ceil(self.next_index / spf))
        return first - self.next_index

    def _release(self, missed: int) -> list[tuple[int, int]]:
        out = []
        self._count_gap(missed)
        for count, arrival in self._held:
            first = self.next_index + missed
            out.append((first, missed))
            missed = 0
            self.next_index = first + count
            self.received += count
            self.clock.update(self.next_index, arrival)
        self._held = []
        return out

    def _count_gap(self, missed: int) -> None:
        if missed:
            self.dropped += missed
            self.gaps += 1

    def stamp(self, index: int) -> float:
        return self.clock.time_of(index)


class Batcher:
    """Cuts a sample stream into fixed-size batches of consecutive samples.

    A gap in the index ends the current batch early, so a batch never spans missing samples.
    """

    def __init__(self, batch_size: int) -> None:
        if batch_size <= 0:
            raise ValueError("batch_size must be positive")
        self.batch_size = batch_size
        self._rows: list[np.ndarray] = []
        self._count = 0
        self._first = 0

    def add(self, first_index: int, rows: np.ndarray) -> list[tuple[int, np.ndarray]]:
        out: list[tuple[int, np.ndarray]] = []
        if self._count and first_index != self._first + self._count:
            out.append(self._take(self._count))
        if not self._count:
            self._first = first_index
        self._rows.append(rows)
        self._count += len(rows)
        while self._count >= self.batch_size:
            out.append(self._take(self.batch_size))
        return out

    def flush(self) -> list[tuple[int, np.ndarray]]:
        return [self._take(self._count)] if self._count else []

    def _take(self, n: int) -> tuple[int, np.ndarray]:
        rows = np.concatenate(self._rows) if len(self._rows) > 1 else self._rows[0]
        batch = (self._first, rows[:n])
        rest = rows[n:]
        self._first += n
        self._count -= n
        self._rows = [rest] if len(rest) else []
        return batch
