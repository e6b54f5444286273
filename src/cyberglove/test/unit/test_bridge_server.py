"""The bridge server over loopback: streams, several clients, and clients that misbehave."""

from __future__ import annotations

import json
import socket
import time

import pytest

from bento_common.waiting import wait_for
from cyberglove.bridge import protocol
from cyberglove.bridge.protocol import EndRecord, StatusRecord


def start_stream(fed, seconds: float = 0, **kw):
    reader = fed.reader(**kw)
    reader.sock.sendall(protocol.connect_line(seconds))
    info = protocol.parse_reply(reader.line())
    wait_for(lambda: fed.server.streaming_count() >= 1, "the stream to start")
    return reader, info


def test_connect_replies_with_the_session_and_streams_at_the_rate(fed_server) -> None:
    fed = fed_server(rate=25.0)
    reader, info = start_stream(fed)
    assert info["version"] == 1 and info["protocol"] == "cyberglove-bridge"
    assert info["sensors"][0] == "G_ThumbRotate" and len(info["sensors"]) == 18
    assert info["rate"] == 25.0 and info["calibration"] == "test@0" and info["duration"] == 0
    fed.feed(100)  # one second of glove samples at 100 Hz
    records = reader.until(lambda r: len([x for x in r if x.seq > 0]) >= 25, "25 samples")
    assert isinstance(records[0], StatusRecord) and records[0].seq == 0
    samples = reader.samples()
    assert [s.seq for s in samples[:25]] == list(range(1, 26))
    assert [s.index for s in samples[:25]] == list(range(0, 100, 4))  # 100 Hz decimated to 25 Hz
    assert samples[1].raw[0] == pytest.approx(0.04) and samples[1].angles[0] == pytest.approx(0.08)


def test_the_glove_rate_itself_is_served_whole(fed_server) -> None:
    fed = fed_server(rate=100.0)
    reader, _ = start_stream(fed)
    fed.feed(50)
    reader.until(lambda r: len(r) >= 51, "50 samples")
    assert [s.index for s in reader.samples()] == list(range(50))


def test_experiment_time_ends_the_stream_with_an_end_record(fed_server) -> None:
    fed = fed_server()
    reader, info = start_stream(fed, seconds=0.3)
    assert info["duration"] == 0.3
    records = reader.until(lambda r: any(isinstance(x, EndRecord) for x in r), "the end record")
    end = records[-1]
    assert end.reason == protocol.END_DURATION and end.samples_sent == len(reader.samples())
    # The connection is back to commands: a second connect streams again.
    reader.sock.sendall(protocol.connect_line(0))
    assert protocol.parse_reply(reader.line())["version"] == 1


def test_stop_ends_the_stream(fed_server) -> None:
    fed = fed_server()
    reader, _ = start_stream(fed)
    fed.feed(8)
    reader.until(lambda r: len(reader.samples()) >= 2, "samples")
    reader.sock.sendall(protocol.STOP_LINE)
    records = reader.until(lambda r: isinstance(r[-1], EndRecord), "the end record")
    assert records[-1].reason == protocol.END_STOPPED
    reader.sock.sendall(b"stop\n")
    assert reader.line().startswith(b"ERR not streaming")


def test_garbage_lines_are_answered_and_the_connection_stays(fed_server) -> None:
    fed = fed_server()
    reader = fed.reader()
    for garbage in (b"hello\n", b"connect soon\n", b"\xff\xfe\x00\n", b"\n", b"GET / HTTP/1.1\r\n"):
        reader.sock.sendall(garbage)
        assert reader.line().startswith(b"ERR "), garbage
    reader.sock.sendall(b"connect 0\r\n")
    assert protocol.parse_reply(reader.line())["version"] == 1
    assert fed.server.stats["bad_lines"] == 5


def test_garbage_while_streaming_does_not_disturb_the_records(fed_server) -> None:
    fed = fed_server(rate=100.0)
    reader, _ = start_stream(fed)
    reader.sock.sendall(b"nonsense\nconnect 5\n")
    fed.feed(20)
    reader.until(lambda r: len(reader.samples()) >= 20, "20 samples")
    assert reader.decoder.skipped_bytes == 0  # no ERR line was mixed into the binary stream


def test_an_over_long_line_closes_only_that_client(fed_server) -> None:
    fed = fed_server(rate=100.0)
    good, _ = start_stream(fed)
    bad = fed.reader()
    wait_for(lambda: fed.server.client_count == 2, "two clients")
    bad.sock.sendall(b"x" * 10000)
    assert bad.line().startswith(b"ERR line longer than 256 bytes")
    assert bad.closed()
    fed.feed(10)
    good.until(lambda r: len(good.samples()) >= 10, "the good client's samples")


def test_two_clients_each_get_their_own_stream(fed_server) -> None:
    fed = fed_server(rate=50.0)
    first, _ = start_stream(fed)
    second, _ = start_stream(fed, seconds=0)
    wait_for(lambda: fed.server.streaming_count() == 2, "two streams")
    fed.feed(40)
    for reader in (first, second):
        reader.until(lambda r, reader=reader: len(reader.samples()) >= 20, "20 samples each")
        assert [s.seq for s in reader.samples()[:20]] == list(range(1, 21))
    first.sock.close()
    fed.feed(10)
    second.until(lambda r: len(second.samples()) >= 25, "the second client carries on")


def test_a_silent_half_open_client_is_closed_after_the_idle_timeout(fed_server) -> None:
    fed = fed_server(idle_timeout=0.3, rate=100.0)
    idle = fed.reader()
    streaming, _ = start_stream(fed)
    assert idle.closed()
    assert fed.server.stats["closed_idle"] == 1
    fed.feed(5)
    streaming.until(lambda r: len(streaming.samples()) >= 5, "the streaming client is unaffected")


def test_a_client_that_stops_reading_is_dropped_and_closed_without_slowing_the_other(fed_server) -> None:
    # 200 samples fed at once, under a loaded machine: a send buffer that holds many bursts, so the reader
    # that reads loses none while the one that does not fills its buffer and is closed
    fed = fed_server(rate=1000.0, max_queued=5, stall_timeout=0.5, send_buffer=1 << 20)
    slow, _ = start_stream(fed, rcvbuf=2048)
    slow.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 2048)
    fast, _ = start_stream(fed)
    wait_for(lambda: fed.server.streaming_count() == 2, "two streams")
    total = 0
    while fed.server.stats["closed_stalled"] == 0:  # keep the glove going until the stall is detected
        fed.feed(200)
        total += 200
        fast.until(lambda r, total=total: len(fast.samples()) >= total, f"{total} samples")
        assert total < 200000, "the stalled client was never closed"
    assert [s.seq for s in fast.samples()] == list(range(1, total + 1))  # nothing lost for the reader
    assert slow.closed()
    assert len(slow.samples()) < total  # what it did not take was dropped, not queued without bound


def test_the_allow_list_refuses_other_addresses(fed_server) -> None:
    fed = fed_server(allow=("10.0.1.0/24",))
    sock = socket.create_connection((fed.host, fed.port), timeout=5)
    reader = fed.reader(sock)
    assert reader.line() == b"ERR this address is not allowed\n"
    assert reader.closed()
    allowed = fed_server(allow=("127.0.0.0/8",))
    reader, info = start_stream(allowed)
    assert info["version"] == 1


def test_clients_beyond_the_maximum_are_refused(fed_server) -> None:
    fed = fed_server(max_clients=1)
    first = fed.connect()
    second = fed.reader(socket.create_connection((fed.host, fed.port), timeout=5))
    assert second.line().startswith(b"ERR the server already has 1 clients")
    first.sendall(b"connect 0\n")
    assert fed.reader(first).line().startswith(b"OK ")


def test_no_glove_yet_is_an_error_reply(fed_server) -> None:
    fed = fed_server()
    fed.server._describe = lambda: {"sensors": [], "glove_rate": 100.0, "calibration": "x"}
    reader = fed.reader()
    reader.sock.sendall(b"connect 0\n")
    assert reader.line().startswith(b"ERR no glove yet")


def test_a_heartbeat_keeps_a_glove_less_stream_alive_and_conditions_are_sent(fed_server) -> None:
    fed = fed_server(heartbeat=0.1)
    reader, _ = start_stream(fed)
    reader.until(lambda r: len(r) >= 3, "heartbeats")
    assert all(isinstance(r, StatusRecord) and r.condition == 0 for r in reader.records[:3])
    fed.server.set_condition(2, "the glove reported that it is unplugged (e g)")
    records = reader.until(lambda r: any(getattr(x, "condition", 0) == 2 for x in r), "the unplugged status")
    assert [r.seq for r in records] == list(range(len(records)))


def test_shutdown_ends_streams_with_the_shutdown_reason(fed_server) -> None:
    fed = fed_server()
    reader, _ = start_stream(fed)
    fed.server.stop()
    records = reader.until(lambda r: any(isinstance(x, EndRecord) for x in r), "the end record")
    assert records[-1].reason == protocol.END_SHUTDOWN
    assert reader.closed()


def test_settings_are_checked() -> None:
    from cyberglove.bridge.server import ServerSettings

    with pytest.raises(ValueError):
        ServerSettings(allow=("10.0.1.300",))
    with pytest.raises(ValueError, match="rate"):
        ServerSettings(rate=0.0)
    with pytest.raises(ValueError, match="port"):
        ServerSettings(port=70000)
    assert json.loads(json.dumps(ServerSettings().allow)) == []


def test_a_client_sending_only_invalid_lines_is_closed_after_the_idle_timeout(fed_server) -> None:
    """Garbage is not activity: a line every 0.1 s must not keep a connection past idle_timeout."""
    fed = fed_server(idle_timeout=0.5)
    babbler = fed.reader()
    sent = 0
    while fed.server.stats["closed_idle"] == 0:
        try:
            babbler.sock.sendall(b"hello\n")
            assert babbler.line().startswith(b"ERR ")
        except (ConnectionError, OSError):
            break  # closed between a reply and the next line
        sent += 1
        assert sent < 100, "ten seconds of invalid lines and the connection is still open"
        time.sleep(0.1)  # the pace of the lines, not a wait for a result
    assert babbler.closed()
    assert fed.server.stats["closed_idle"] == 1
