"""When the replies of an emulated half-duplex bus would have finished arriving on the wire.

A pseudo-terminal moves bytes instantly, so the emulator holds replies back until the moment they
would be complete on a real bus: the instruction's bytes, then per replying servo its Return Delay
Time and its status packet, at 10 bits per byte at the bus's baud rate, each transfer starting when
the bus is free. The replies to one instruction leave together when the last one is complete.
"""

from __future__ import annotations

from collections import deque
from typing import Sequence

from bento_controller.emulator.bus_emulator import Reply

BITS_PER_BYTE = 10  # start + 8 data + stop


class ReplySchedule:
    """The replies waiting for their wire time, and how late the serving thread sent them."""

    def __init__(self) -> None:
        self._outbox: deque[tuple[float, bytes]] = deque()
        self._bus_free_at = 0.0
        self._due = 0.0  # when the burst last popped was due
        # How late replies left against their modelled wire time (scheduling, load) [s].
        # longest_gap_s: the longest the serving thread went without running (descheduled) [s].
        self.lateness = {"count": 0, "total_s": 0.0, "max_s": 0.0, "longest_gap_s": 0.0}

    def __len__(self) -> int:
        return len(self._outbox)

    @property
    def next_due(self) -> float | None:
        return self._outbox[0][0] if self._outbox else None

    def reset(self, now: float) -> None:
        """Forget what is waiting (the port went away) and take the bus as free from ``now``."""
        self._outbox.clear()
        self._bus_free_at = now

    def clear(self) -> None:
        self._outbox.clear()

    def add(self, now: float, packet_size: int, replies: Sequence[Reply], baud: int) -> None:
        """The replies to one instruction of ``packet_size`` bytes that arrived at ``now``."""
        per_byte = BITS_PER_BYTE / float(baud)
        t = max(now, self._bus_free_at) + packet_size * per_byte
        for reply in replies:
            t += reply.delay_s + len(reply.data) * per_byte
        if replies:
            # One write when the last reply is complete: the host adapter hands over received
            # bytes in USB-sized chunks anyway, and one wake-up per instruction keeps the
            # emulator's own scheduling out of the timing.
            self._outbox.append((t, b"".join(r.data for r in replies)))
        self._bus_free_at = t

    def pop_due(self, now: float) -> bytes | None:
        """The next burst whose time has come (None: none yet); ``sent`` records its lateness."""
        if not self._outbox or self._outbox[0][0] > now:
            return None
        due, data = self._outbox.popleft()
        self._due = due
        return data

    def sent(self, at: float) -> None:
        """The burst last popped went out at ``at``."""
        late = at - self._due
        self.lateness["count"] += 1
        self.lateness["total_s"] += late
        self.lateness["max_s"] = max(self.lateness["max_s"], late)

    def awake(self, gap: float) -> None:
        """The serving thread ran again after ``gap`` seconds."""
        if gap > self.lateness["longest_gap_s"]:
            self.lateness["longest_gap_s"] = gap

    def report(self) -> str:
        n = self.lateness["count"]
        mean = self.lateness["total_s"] / n if n else 0.0
        return (f"reply lateness mean {mean * 1e6:.0f} us, max {self.lateness['max_s'] * 1e6:.0f} us "
                f"over {n} bursts")
