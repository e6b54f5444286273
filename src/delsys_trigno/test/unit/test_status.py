"""The trigno node's diagnostics, built in the core as bento_common statuses: levels, summary, values."""

from __future__ import annotations

import pytest

from bento_common.diagnostics import ERROR, OK, WARN
from delsys_trigno.client.settings import StreamerConfig
from delsys_trigno.client.status import STATUS_NAME, StatusReport, state_level
from delsys_trigno.client.streamer import (
    STATE_CONNECTING,
    STATE_DISCONNECTED,
    STATE_STALLED,
    STATE_STOPPED,
    STATE_STOPPED_BY_BASE,
    STATE_STREAMING,
    SessionInfo,
    StreamStats,
    TrignoStreamer,
)


@pytest.mark.parametrize(
    ("state", "level"),
    [
        (STATE_STREAMING, OK),
        (STATE_CONNECTING, WARN),
        (STATE_STALLED, WARN),
        (STATE_STOPPED_BY_BASE, WARN),
        (STATE_DISCONNECTED, ERROR),
        (STATE_STOPPED, ERROR),
    ],
)
def test_each_state_has_its_level(state: str, level: int) -> None:
    assert state_level(state) == level


def streamer() -> TrignoStreamer:
    s = TrignoStreamer(StreamerConfig(host="tcu", command_port=50040), lambda *args: None)
    s.state, s.state_detail = STATE_STREAMING, "session 2: emg, acc"
    s.sessions, s.errors, s.last_error = 2, 1, "the base station closed the emg port"
    s.session = SessionInfo("Delsys Trigno System Digital Protocol Version 3.6.0", 0.0135, {}, {})
    s.stats = {"emg": StreamStats(received=4000, rate=2000.0), "acc": StreamStats(received=296, rate=148.148)}
    return s


def test_a_streaming_base_station_reports_every_value() -> None:
    s = streamer()
    [status] = StatusReport(s)(10.0)
    assert (status.name, status.level, status.hardware_id) == (STATUS_NAME, OK, "tcu:50040")
    assert status.message == "streaming: session 2: emg, acc"
    values = dict(status.values)
    assert values["host"] == "tcu:50040" and values["sessions"] == "2" and values["connection errors"] == "1"
    assert values["banner"].startswith("Delsys Trigno")
    assert values["emg rate nominal [Hz]"] == "2000.000" and values["acc samples received"] == "296"
    assert list(values)[-7:] == [f"emg {key}" for key in (
        "rate nominal [Hz]", "rate measured [Hz]", "samples received", "samples dropped", "gaps",
        "samples misaligned", "partial-sample bytes discarded")]


def test_rates_are_measured_between_reports() -> None:
    s = streamer()
    report = StatusReport(s)
    report(10.0)
    s.stats["emg"].received += 1000
    [status] = report(10.5)
    assert dict(status.values)["emg rate measured [Hz]"] == "2000.0"


def test_loss_recovered_from_is_named_without_raising_the_level() -> None:
    s = streamer()
    s.stats["emg"].dropped = 27
    s.stats["acc"].partial_bytes = 12
    [status] = StatusReport(s)(10.0)
    assert status.level == OK
    assert status.message == "streaming: session 2: emg, acc (data lost earlier on acc, emg)"
    s.state, s.state_detail = STATE_DISCONNECTED, "retrying in 0.5 s"
    [status] = StatusReport(s)(11.0)
    assert (status.level, status.message) == (ERROR, "disconnected: retrying in 0.5 s")
