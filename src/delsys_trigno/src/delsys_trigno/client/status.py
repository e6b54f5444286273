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
    StreamStats,
    TrignoStreamer,
)
from delsys_trigno.protocol import STREAMS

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


def channel_name(stream: str, channel: int) -> str:
    """A data column as the SDK numbers it: sensor 1..16, and for AUX the value within the sensor."""
    per_sensor = STREAMS[stream].values_per_sensor
    sensor, value = divmod(channel, per_sensor)
    return f"sensor {sensor + 1}" if per_sensor == 1 else f"sensor {sensor + 1} value {value + 1}"


def channel_counts(stream: str, stats: StreamStats) -> str:
    """Out-of-range values per channel, e.g. ``sensor 1: 270, sensor 2: 270``; ``none`` if none."""
    counts = sorted(stats.out_of_range_channels.items())
    return ", ".join(f"{channel_name(stream, c)}: {n}" for c, n in counts) or "none"


class StatusReport:
    """Diagnostics of a streamer, with the sample rates measured between calls."""

    def __init__(self, streamer: TrignoStreamer) -> None:
        self.streamer = streamer
        self._last: dict[str, tuple[float, int]] = {}
        self._measured: dict[str, float] = {}
        self._out_of_range_reported: dict[str, int] = {}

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
            status.add(f"{name} samples out of range", stats.out_of_range)
            status.add(f"{name} out of range by channel", channel_counts(name, stats))
            if stats.dropped or stats.misaligned or stats.partial_bytes or stats.out_of_range:
                lost.append(name)
            self._report_out_of_range(status, name, stats)
        if lost and status.level == OK:
            # Loss that was recovered from stays visible without raising the level.
            status.message += " (data lost earlier on " + ", ".join(lost) + ")"
        return [status]

    def _report_out_of_range(self, status: Status, name: str, stats: StreamStats) -> None:
        """WARN while samples beyond the sensor's range arrive: how many since the last report, where."""
        new = stats.out_of_range - self._out_of_range_reported.get(name, 0)
        self._out_of_range_reported[name] = stats.out_of_range
        if new:
            status.escalate(WARN, f"{new} {name} samples out of range rejected "
                                  f"({channel_counts(name, stats)})")

    def _rate(self, name: str, received: int, now: float) -> float:
        last_t, last_n = self._last.setdefault(name, (now, received))
        if now - last_t >= RATE_INTERVAL:
            self._measured[name] = (received - last_n) / (now - last_t)
            self._last[name] = (now, received)
        return self._measured.get(name, 0.0)
