"""BridgeClient against the bridge server on loopback: samples, experiment time, loss and return."""

from __future__ import annotations

import pytest

from bento_common.waiting import Inbox, wait_for
from cyberglove.bridge.client import BridgeClient, ClientSettings


def client_for(fed, inbox: Inbox, events: Inbox, **kw) -> BridgeClient:
    settings = ClientSettings("127.0.0.1", fed.port, retry_initial=0.05, retry_max=0.2, **kw)
    client = BridgeClient(settings, lambda record, arrival: inbox((record, arrival)),
                          lambda kind, text: events((kind, text)))
    client.start()
    return client


def test_samples_arrive_with_the_session_description(fed_server) -> None:
    fed = fed_server(rate=100.0)
    samples, events = Inbox(), Inbox()
    client = client_for(fed, samples, events)
    try:
        events.wait_message(lambda e: e[0] == "session", "the session")
        assert "cyberglove-bridge v1" in next(e for e in events.items() if e[0] == "session")[1]
        assert client.info["sensors"][0] == "G_ThumbRotate"
        fed.feed(10)
        got = samples.wait_count(10, "10 samples")
        assert [r.index for r, _ in got] == list(range(10))
        assert client.stats["gaps"] == 0 and client.stats["samples"] == 10
    finally:
        client.stop()
    wait_for(lambda: fed.server.streaming_count() == 0, "the stop to reach the server")


def test_the_experiment_time_finishes_the_client(fed_server) -> None:
    fed = fed_server()
    samples, events = Inbox(), Inbox()
    client = client_for(fed, samples, events, duration=0.2)
    try:
        events.wait_message(lambda e: e[0] == "finished", "the client to finish")
        assert client.finished.is_set()
        assert client.stats["connects"] == 1
    finally:
        client.stop()


def test_a_lost_server_is_reconnected_when_it_returns(fed_server, tmp_path) -> None:
    fed = fed_server(rate=100.0)
    port_file = tmp_path / "port"
    port_file.write_text(f"{fed.port}\n")
    samples, events = Inbox(), Inbox()
    settings = ClientSettings("127.0.0.1", 0, port_file=str(port_file), retry_initial=0.05, retry_max=0.2)
    client = BridgeClient(settings, lambda r, a: samples((r, a)), lambda k, t: events((k, t)))
    client.start()
    try:
        events.wait_message(lambda e: e[0] == "session", "the first session")
        fed.feed(5)
        samples.wait_count(5, "samples from the first server")
        fed.server.stop()
        events.wait_message(lambda e: e[0] == "end" and "shutting down" in e[1], "the shutdown end record")
        mark = events.mark()
        events.wait_message(lambda e: e[0] == "lost", "the failed reconnection", since=mark)
        second = fed_server(rate=100.0)  # the server returns, on another port
        port_file.write_text(f"{second.port}\n")
        events.wait_message(lambda e: e[0] == "session", "the second session", since=mark)
        before = samples.mark()
        second.feed(5)
        samples.wait_count(5, "samples from the returned server", since=before)
        assert client.stats["connects"] >= 2
        assert not client.finished.is_set()
    finally:
        client.stop()


def test_a_silent_server_counts_as_lost(fed_server) -> None:
    import socket

    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    events = Inbox()
    settings = ClientSettings("127.0.0.1", listener.getsockname()[1], receive_timeout=1.5, retry_initial=0.05)
    client = BridgeClient(settings, lambda r, a: None, lambda k, t: events((k, t)))
    client.start()
    try:
        event = events.wait_message(lambda e: e[0] == "lost", "the silent server to count as lost")
        assert "nothing received" in event[1] or "timed out" in event[1]
    finally:
        client.stop()
        listener.close()


def test_settings_are_checked() -> None:
    with pytest.raises(ValueError, match="duration"):
        ClientSettings("h", duration=-1.0)
    with pytest.raises(ValueError, match="receive_timeout"):
        ClientSettings("h", receive_timeout=0.5)
