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
    assert list(values)[-9:] == [f"emg {key}" for key in (
        "rate nominal [Hz]", "rate measured [Hz]", "samples received", "samples dropped", "gaps",
        "samples misaligned", "partial-sample bytes discarded", "samples out of range",
        "out of range by channel")]
    assert values["emg samples out of range"] == "0" and values["emg out of range by channel"] == "none"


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


def test_out_of_range_samples_warn_with_the_count_and_the_channel_while_they_arrive() -> None:
    s = streamer()
    report = StatusReport(s)
    s.stats["emg"].out_of_range = 54
    s.stats["emg"].out_of_range_channels = {0: 54, 1: 54}
    s.stats["acc"].out_of_range = 2
    s.stats["acc"].out_of_range_channels = {13: 2}
    [status] = report(10.0)
    assert status.level == WARN
    assert status.message == "2 acc samples out of range rejected (sensor 5 value 2: 2)"
    values = dict(status.values)
    assert values["emg samples out of range"] == "54"
    assert values["emg out of range by channel"] == "sensor 1: 54, sensor 2: 54"
    s.stats["acc"].out_of_range_channels = {}
    s.stats["acc"].out_of_range = 2
    [status] = report(11.0)  # none since: OK again, the counts stay
    assert status.level == OK and "data lost earlier on acc, emg" in status.message
    s.stats["emg"].out_of_range = 81
    [status] = report(12.0)
    assert (status.level, status.message) == (WARN, "27 emg samples out of range rejected "
                                                    "(sensor 1: 54, sensor 2: 54)")
