"""The client and the streamer against the emulator over loopback TCP, with faults."""

from __future__ import annotations

import select
import socket
import threading
import time

import numpy as np
import pytest

from bento_common.waiting import wait_for
from delsys_trigno.client.command import (
    CannotCompleteError,
    InvalidCommandError,
    TrignoConnectionError,
    TrignoProtocolError,
    TrignoTimeoutError,
)
from delsys_trigno.client.connection import DataConnection, TrignoClient
from delsys_trigno.client.settings import StreamerConfig
from delsys_trigno.client.streamer import StreamStats, TrignoStreamer
from delsys_trigno.emulator.sensors import sensors_from_config
from delsys_trigno.emulator.sim_signal import (
    COUNTER_AUX_STEP,
    COUNTER_EMG_STEP,
    COUNTER_MODULUS,
    counter_index,
)
from delsys_trigno.emulator.trigno_sim import TrignoSim
from delsys_trigno.protocol import AUX_SAMPLES_PER_FRAME, FRAME_INTERVAL, STREAMS

SENSORS = [{"sensor": n, "type": "D", "mode": 40} for n in range(1, 5)] + [
    {"sensor": 5, "type": "L", "mode": 66}
]


@pytest.fixture()
def sim():
    emulator = TrignoSim(sensors=sensors_from_config(SENSORS), signal="counter").start()
    yield emulator
    emulator.stop()


class Collector:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.batches: dict = {}
        self.states: list = []

    def on_samples(self, stream, first, rows, stamp, missed) -> None:
        with self.lock:
            self.batches.setdefault(stream, []).append((first, rows.copy(), stamp, missed, time.time()))

    def on_state(self, state, detail) -> None:
        with self.lock:
            self.states.append((state, detail))

    def get(self, stream: str) -> list:
        with self.lock:
            return list(self.batches.get(stream, []))

    def samples(self, stream: str) -> int:
        return sum(len(b[1]) for b in self.get(stream))


@pytest.fixture()
def streaming(sim):
    collector = Collector()
    ports = {name: sim.ports[name] for name in ("emg", "acc", "im_emg", "im_aux")}
    config = StreamerConfig(
        command_port=sim.ports["command"], ports=ports, backoff_initial=0.1, stall_timeout=0.3
    )
    streamer = TrignoStreamer(config, collector.on_samples, collector.on_state)
    streamer.start()
    wait_for(lambda: collector.samples("emg") >= 540, what="EMG samples")
    yield sim, streamer, collector
    streamer.stop()


def check_counter(batches, reported_gaps_may_shift: bool = False) -> None:
    """first_sample and the data's counter agree for every sample: nothing lost unseen, nothing shifted.

    The counter encodes each sample's index on the emulator's acquisition clock, which runs on through
    reconnections, so the offset stays that of the first batch. With `reported_gaps_may_shift`, a
    batch after a reported gap may start a new comparison (for a sender slower than real time, which
    no receiver can tell from one that lost frames).
    """
    offsets = []
    for first, rows, _, missed, _ in batches:
        codes = counter_index(rows, COUNTER_EMG_STEP)
        np.testing.assert_array_equal(np.diff(codes) % 8192, 1)
        offset = (first - int(codes[0])) % 8192
        if not offsets or (reported_gaps_may_shift and missed):
            offsets.append(offset)
        assert offset == offsets[-1], (first, offset, offsets)


def test_queries_and_refusals(sim) -> None:
    client = TrignoClient("127.0.0.1", sim.ports["command"], timeout=5.0)
    assert client.connect().startswith("Delsys Trigno System Digital Protocol Version")
    assert client.protocol_version == "3.6.0"
    assert client.sensor_paired(1) and not client.sensor_paired(9)
    assert client.sensor_type(5) == "L"
    assert client.sensor_mode(5) == 66
    assert client.channel_rate(1) == pytest.approx(2000.0)
    assert client.channel_units(1) == "V"
    assert client.frame_interval() == pytest.approx(0.0135)
    assert client.max_samples("EMG") == 27
    assert client.backwards_compatibility() and client.upsampling()
    client.set_upsample(False)
    client.set_backwards_compatibility(False)
    assert client.max_samples("EMG") == 26
    assert client.set_sensor_mode(1, 65).startswith("SENSOR 1")
    with pytest.raises(InvalidCommandError):
        client.query("FLY TO THE MOON")
    with pytest.raises(CannotCompleteError):
        client.sensor_type(9)
    with pytest.raises(ValueError):
        client.sensor_mode(17)
    client.start()
    with pytest.raises(CannotCompleteError):
        client.set_upsample(True)
    client.stop()
    client.close()


def test_replies_split_at_random_bytes_are_reassembled(sim) -> None:
    sim.split_writes(max_chunk=3, delay=0.001)
    client = TrignoClient("127.0.0.1", sim.ports["command"], timeout=5.0)
    client.connect()
    for _ in range(5):
        assert client.query("SENSOR 1 CHANNEL 1 RATE?") == "2000"
    client.close()


def test_malformed_replies_give_clear_errors(sim) -> None:
    client = TrignoClient("127.0.0.1", sim.ports["command"], timeout=0.5)
    client.connect()
    sim.inject_reply(b"\xff\xfe\r\n\r\n")
    with pytest.raises(TrignoProtocolError, match="non-ASCII"):
        client.query("VERSION?")
    assert not client.connected and "non-ASCII" in client.failure
    client.connect()
    sim.inject_reply(b"OK")  # never terminated
    with pytest.raises(TrignoTimeoutError, match=r"no complete reply to 'START'.*b'OK'"):
        client.start()
    assert not client.connected
    with pytest.raises(TrignoConnectionError, match="not connected"):
        client.query("VERSION?")


def test_not_a_trigno_server(sim) -> None:
    sim.banner = "Welcome to something else"
    with pytest.raises(TrignoProtocolError, match="not a Trigno SDK server"):
        TrignoClient("127.0.0.1", sim.ports["command"], timeout=2.0).connect()


def test_nothing_listening_is_a_connection_error() -> None:
    emulator = TrignoSim().start()
    port = emulator.ports["command"]
    emulator.stop()
    with pytest.raises(TrignoConnectionError, match="cannot connect"):
        TrignoClient("127.0.0.1", port, timeout=1.0).connect()


def test_streams_every_sample_with_stamps_on_the_emulator_clock(streaming) -> None:
    sim, streamer, collector = streaming
    wait_for(lambda: collector.samples("emg") >= 4000, what="2 s of EMG")
    emg = collector.get("emg")
    check_counter(emg)
    assert [b[0] for b in emg] == list(np.cumsum([0] + [len(b[1]) for b in emg[:-1]]))
    assert collector.samples("acc") > 0 and "im_aux" in streamer.trackers
    errors = [stamp - sim.sample_time("emg", first) for first, _, stamp, _, _ in emg[100:]]
    assert np.max(np.abs(errors)) < 0.005, (
        "stamps on the emulator's sample clock (the benchmark measures how close)"
    )
    quat = collector.get("im_aux")[-1][1].reshape(-1, 16, 9)[:, 4, :4]
    assert quat.shape == (len(quat), 4)
    stats = streamer.stats["emg"]
    assert stats.dropped == 0 and stats.misaligned == 0 and stats.partial_bytes == 0


def test_reconnects_after_the_base_station_drops(streaming) -> None:
    sim, streamer, collector = streaming
    sim.close_connections()
    wait_for(lambda: streamer.sessions >= 2 and streamer.state == "streaming", what="a second session")
    before = collector.samples("emg")
    wait_for(lambda: collector.samples("emg") > before + 270, what="EMG after reconnecting")
    assert any(state == "disconnected" for state, _ in collector.states)
    assert streamer.stats["emg"].gaps >= 1
    firsts = [b[0] for b in collector.get("emg")]
    assert all(b > a for a, b in zip(firsts, firsts[1:]))


def test_after_a_reconnect_every_sample_has_its_exact_index(streaming) -> None:
    """The base station drops every connection at a known frame; frames acquired until the client is
    back are lost, whole, and every later sample is published with the index of its acquisition.

    The counter signal encodes each sample's index on the base station's acquisition clock, which runs
    on while nobody is connected, so the published index must equal the encoded one, sample by sample.
    """
    sim, streamer, collector = streaming
    drop_frame = sim.frames_sent["emg"] + 10
    sim.close_at_frame(drop_frame)
    wait_for(lambda: streamer.sessions >= 2 and streamer.state == "streaming", "the session after the drop")
    resumed = sim.session_frame
    assert resumed > drop_frame
    after = drop_frame * 27
    wait_for(lambda: sum(len(b[1]) for b in collector.get("emg") if b[0] > after) >= 2000, "1 s of EMG")
    wait_for(lambda: any(b[0] > drop_frame * 2 for b in collector.get("acc")), "ACC after it")
    for stream, step, per_frame in (("emg", COUNTER_EMG_STEP, 27), ("acc", COUNTER_AUX_STEP, 2)):
        batches = collector.get(stream)
        for first, rows, _, _, _ in batches:
            published = (first + np.arange(len(rows))) % COUNTER_MODULUS
            np.testing.assert_array_equal(published, counter_index(rows, step), f"{stream} from {first}")
        [(first, missed)] = [(b[0], b[3]) for b in batches if b[3]]
        assert (first, missed) == (resumed * per_frame, (resumed - drop_frame) * per_frame), stream
        assert streamer.stats[stream].dropped == missed and streamer.stats[stream].gaps == 1


def test_reconnects_with_backoff_while_the_base_station_is_away(sim) -> None:
    collector = Collector()
    config = StreamerConfig(command_port=sim.ports["command"], backoff_initial=0.05, backoff_max=0.2)
    config.ports = {name: sim.ports[name] for name in ("emg", "acc", "im_emg", "im_aux")}
    config.command_port = 1  # nothing listens there
    streamer = TrignoStreamer(config, collector.on_samples, collector.on_state)
    streamer.start()
    try:
        wait_for(lambda: streamer.errors >= 3, what="repeated connection attempts")
        assert "cannot connect" in streamer.last_error
        streamer.config.command_port = sim.ports["command"]
        streamer.client.port = sim.ports["command"]
        wait_for(lambda: collector.samples("emg") > 0, what="streaming once the base station is back")
    finally:
        streamer.stop()


def test_stall_is_detected_and_a_backlog_loses_nothing(streaming) -> None:
    sim, streamer, collector = streaming
    sim.stall(0.8, drop=False)
    wait_for(lambda: streamer.state == "stalled", what="stalled state")
    wait_for(lambda: streamer.state == "streaming", what="streaming again")
    before = collector.samples("emg")
    wait_for(lambda: collector.samples("emg") > before + 540, what="EMG after the stall")
    assert streamer.stats["emg"].dropped == 0
    check_counter(collector.get("emg"))


def test_lost_frames_are_counted_exactly(streaming) -> None:
    sim, streamer, collector = streaming
    sim.stall(0.6, drop=True)
    wait_for(lambda: streamer.stats["emg"].gaps >= 1, what="a gap")
    before = collector.samples("emg")
    wait_for(lambda: collector.samples("emg") > before + 270, what="EMG after the gap")
    emg = collector.get("emg")
    check_counter(emg)
    dropped = streamer.stats["emg"].dropped
    assert abs(dropped - 0.6 * 2000) < 27 * 3 and dropped % 27 == 0


def test_split_writes_keep_alignment(streaming) -> None:
    sim, streamer, collector = streaming
    # Some 80 writes per frame, with pauses: on a loaded computer the emulator can fall behind real
    # time, which the client rightly counts as lost frames; alignment is what is checked here.
    sim.split_writes(max_chunk=61)
    before = collector.samples("emg")
    wait_for(lambda: collector.samples("emg") > before + 1000, what="EMG with split writes")
    sim.split_writes(0)
    check_counter(collector.get("emg"), reported_gaps_may_shift=True)
    assert streamer.stats["emg"].misaligned == 0


def test_short_write_and_corruption_are_reported_and_repaired(streaming) -> None:
    sim, streamer, collector = streaming
    sim.short_write("emg")
    wait_for(lambda: streamer.stats["emg"].partial_bytes > 0, what="discarded partial sample")
    wait_for(lambda: streamer.sessions >= 2 and streamer.state == "streaming", what="a new session")
    sim.corrupt("emg", 3)
    wait_for(lambda: streamer.stats["emg"].misaligned > 0, what="misalignment detected")
    wait_for(lambda: streamer.sessions >= 3 and streamer.state == "streaming", what="realigned")
    before = collector.samples("emg")
    wait_for(lambda: collector.samples("emg") > before + 270, what="EMG after realigning")
    for _, rows, _, _, _ in collector.get("emg"):
        assert np.max(np.abs(rows)) <= 0.011  # nothing misaligned was ever handed out
    check_counter(collector.get("emg"))


def test_async_stopped_restarts_streaming_and_query_passes_through(streaming) -> None:
    sim, streamer, collector = streaming
    assert streamer.query("SENSOR 5 MODE?") == (True, "66")
    assert streamer.query("NONSENSE") == (False, "INVALID COMMAND")
    sim.trigger_stop()
    wait_for(lambda: streamer.sessions >= 2 and streamer.state == "streaming", what="restart after STOPPED")
    assert any("STOPPED" in detail for _, detail in collector.states)


def test_clean_stop_sends_stop_and_closes(sim) -> None:
    collector = Collector()
    ports = {name: sim.ports[name] for name in ("emg", "acc", "im_emg", "im_aux")}
    streamer = TrignoStreamer(
        StreamerConfig(command_port=sim.ports["command"], ports=ports), collector.on_samples
    )
    streamer.start()
    wait_for(lambda: collector.samples("emg") > 0, what="EMG")
    streamer.stop()
    assert sim.commands[-1] == "STOP"
    wait_for(lambda: sim.clients("command") == 0 and sim.clients("emg") == 0, what="sockets closed")
    assert streamer.state == "stopped"


def test_a_read_is_timed_after_every_frame_it_takes() -> None:
    """A frame that comes in between select's wake-up and the read must not be dated to the wake-up.

    On a loaded computer the ACC port was once read more than a frame after select returned (the EMG
    batch was being published first), the read took the next frame too, and the ACC stamps ran a
    frame (13 ms) early for seconds. Here the second frame is sent, deterministically, after the
    wake-up and before the read.
    """
    spec = STREAMS["acc"]
    rate = AUX_SAMPLES_PER_FRAME / FRAME_INTERVAL
    frame = np.full((AUX_SAMPLES_PER_FRAME, spec.channels), 0.5, dtype="<f4").tobytes()
    received: list = []
    streamer = TrignoStreamer(StreamerConfig(), lambda *args: received.append(args))
    streamer.trackers["acc"] = StreamerConfig().tracker(rate, AUX_SAMPLES_PER_FRAME)
    streamer.stats["acc"] = StreamStats()
    streamer._bad_reads["acc"] = 0
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as server:
        server.bind(("127.0.0.1", 0))
        server.listen(1)
        conn = DataConnection(spec, "127.0.0.1", server.getsockname()[1])
        conn.connect(5.0)
        peer, _ = server.accept()
        try:
            peer.sendall(frame)
            assert select.select([conn], [], [], 10.0)[0], "the first frame never arrived"
            woken = time.time()
            time.sleep(3 * FRAME_INTERVAL)  # another stream is handed out meanwhile
            second_sent = time.time()
            peer.sendall(frame)
            wait_for(
                lambda: len(conn._sock.recv(2 * len(frame), socket.MSG_PEEK)) == 2 * len(frame),
                what="both frames in the socket buffer",
            )
            streamer._read_ready([conn])
        finally:
            peer.close()
            conn.close()
    assert [(first, len(rows)) for _, first, rows, _, _ in received] == [(0, 2 * AUX_SAMPLES_PER_FRAME)]
    clock = streamer.trackers["acc"].clock
    # The read says its last sample's frame ended no earlier than that frame was sent.
    assert clock.time_of(2 * AUX_SAMPLES_PER_FRAME) >= second_sent > woken + 2 * FRAME_INTERVAL


def test_emg_beyond_the_sensor_range_is_withheld_and_counted_per_channel(streaming) -> None:
    sim, streamer, collector = streaming
    wait_for(lambda: collector.samples("emg") > 270, what="EMG before the fault")
    sim.out_of_range([1, 2], 0.3, 1000.0)
    wait_for(lambda: streamer.stats["emg"].out_of_range > 0, what="out-of-range samples counted")
    before = collector.samples("emg")
    wait_for(lambda: collector.samples("emg") > before + 540, what="EMG after the fault")
    stats = streamer.stats["emg"]
    assert stats.out_of_range > 0 and stats.out_of_range % 27 == 0  # whole frames read +-1000 V
    assert stats.out_of_range_channels == {0: stats.out_of_range, 1: stats.out_of_range}
    assert stats.misaligned == 0 and streamer.sessions == 1  # an aligned stream is not restarted
    for _, rows, _, _, _ in collector.get("emg"):
        assert np.max(np.abs(rows)) <= 0.011  # nothing beyond the range was ever handed out
    check_counter(collector.get("emg"))
