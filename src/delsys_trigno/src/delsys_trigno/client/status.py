"""The streamer's diagnostics: severity rules and values, as `bento_common.diagnostics` statuses.

The node only converts the statuses to a DiagnosticArray and publishes them, as every driver of the
stack does, so these rules are tested without ROS.
"""

from __future__ import annotations

from bento_common.diagnostics import ERROR, OK, WARN, Status
from delsys_trigno.client.streamer import (
    STATE_CONNECTING,
    STATE_STALLED,
    STATE_STOPPED_BY_BASE,
    STATE_STREAMING,
    TrignoStreamer,
)

STATUS_NAME = "trigno: Trigno base station"
RATE_INTERVAL = 0.5  # [s] over which a sample rate is measured
WARN_STATES = (STATE_STALLED, STATE_CONNECTING, STATE_STOPPED_BY_BASE)


def state_level(state: str) -> int:
    """OK while streaming; WARN while it may come back by itself; ERROR while disconnected or stopped."""
    if state == STATE_STREAMING:
        return OK
    if state in WARN_STATES:
        return WARN
    return ERROR


class StatusReport:
    """Diagnostics of a streamer, with the sample rates measured between calls."""

    def __init__(self, streamer: TrignoStreamer) -> None:
        self.streamer = streamer
        self._last: dict[str, tuple[float, int]] = {}
        self._measured: dict[str, float] = {}

    def __call__(self, now: float) -> list[Status]:
        s = self.streamer
        summary = s.state if not s.state_detail else f"{s.state}: {s.state_detail}"
        address = f"{s.config.host}:{s.config.command_port}"
        status = Status(STATUS_NAME, state_level(s.state), summary, address)
        status.add("state", s.state).add("detail", s.state_detail)
        status.add("host", address)
        status.add("sessions", s.sessions).add("connection errors", s.errors).add("last error", s.last_error)
        status.add("unsolicited replies", s.client.unsolicited_replies)
        if s.session is not None:
            status.add("banner", s.session.banner)
        lost = []
        for name, stats in sorted(s.stats.items()):
            status.add(f"{name} rate nominal [Hz]", f"{stats.rate:.3f}")
            status.add(f"{name} rate measured [Hz]", f"{self._rate(name, stats.received, now):.1f}")
            status.add(f"{name} samples received", stats.received)
            status.add(f"{name} samples dropped", stats.dropped)
            status.add(f"{name} gaps", stats.gaps)
            status.add(f"{name} samples misaligned", stats.misaligned)
            status.add(f"{name} partial-sample bytes discarded", stats.partial_bytes)
            if stats.dropped or stats.misaligned or stats.partial_bytes:
                lost.append(name)
        if lost and status.level == OK:
            # Loss that was recovered from stays visible without raising the level.
            status.message += " (data lost earlier on " + ", ".join(lost) + ")"
        return [status]

    def _rate(self, name: str, received: int, now: float) -> float:
        last_t, last_n = self._last.setdefault(name, (now, received))
        if now - last_t >= RATE_INTERVAL:
            self._measured[name] = (received - last_n) / (now - last_t)
            self._last[name] = (now, received)
        return self._measured.get(name, 0.0)
