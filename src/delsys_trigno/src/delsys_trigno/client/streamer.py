"""A streaming session with the TCU that survives drops: connect, configure, START, read, recover.

The streamer runs in its own thread and hands whole, counted, time-stamped samples to callbacks. It
never publishes misaligned data: a read holding values no float from a sensor is (NaN, absurdly tiny)
is counted, withheld, and if it persists the session is restarted, which realigns the stream. A read
holding a value beyond the sensor's range (EMG beyond `emg_range`) is withheld the same way and
counted per channel, without a restart: the stream is aligned, a sensor reads what it cannot.
"""

from __future__ import annotations

import contextlib
import select
import threading
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from delsys_trigno.client.command import (
    REPLY_CANNOT_COMPLETE,
    REPLY_INVALID,
    TrignoCommandError,
    TrignoError,
    TrignoTimeoutError,
)
from delsys_trigno.client.connection import DataConnection, DataPortClosedError, TrignoClient
from delsys_trigno.client.settings import StreamerConfig
from delsys_trigno.client.stream import StreamTracker, count_implausible, out_of_range
from delsys_trigno.protocol import ASYNC_STOPPED, FRAME_INTERVAL, IMU_MODES, ORIENTATION_MODES, STREAMS

STATE_CONNECTING = "connecting"
STATE_STREAMING = "streaming"
STATE_STALLED = "stalled"
STATE_DISCONNECTED = "disconnected"
STATE_STOPPED_BY_BASE = "stopped by base station"
STATE_STOPPED = "stopped"


@dataclass
class SensorInfo:
    number: int
    paired: bool
    type: str = ""
    mode: int | None = None


@dataclass
class SessionInfo:
    banner: str
    frame_interval: float
    streams: dict[str, tuple[float, int]]  # name -> (rate, samples per frame)
    sensors: dict[int, SensorInfo]


@dataclass
class StreamStats:
    received: int = 0
    dropped: int = 0
    gaps: int = 0
    misaligned: int = 0
    out_of_range: int = 0  # samples withheld for a value beyond the sensor's range
    out_of_range_channels: dict = field(default_factory=dict)  # channel (column) -> values beyond it
    partial_bytes: int = 0
    rate: float = 0.0


SamplesCallback = Callable[[str, int, np.ndarray, float, int], None]


class TrignoStreamer:
    """Owns the command client, the data connections and one `StreamTracker` per stream."""

    def __init__(
        self,
        config: StreamerConfig,
        on_samples: SamplesCallback,
        on_state: Callable[[str, str], None] | None = None,
        on_session: Callable[[SessionInfo], None] | None = None,
    ) -> None:
        self.config = config
        self.on_samples = on_samples
        self.on_state = on_state
        self.on_session = on_session
        self.client = TrignoClient(config.host, config.command_port, config.command_timeout)
        self.state = STATE_STOPPED
        self.state_detail = ""
        self.session: SessionInfo | None = None
        self.sessions = 0
        self.errors = 0
        self.last_error = ""
        self.trackers: dict[str, StreamTracker] = {}
        self.stats: dict[str, StreamStats] = {}
        self._connections: list[DataConnection] = []
        self._bad_reads: dict[str, int] = {}
        self._held: dict[str, list[np.ndarray]] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    # -- lifecycle -----------------------------------------------------------------------------
    def start(self) -> None:
        self._stop.clear()
        self._thread = threading.Thread(target=self.run, name="trigno-streamer", daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """Leave the loop, send STOP and close every socket."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None

    def run(self) -> None:
        backoff = self.config.backoff_initial
        while not self._stop.is_set():
            try:
                self._set_state(STATE_CONNECTING, f"{self.config.host}:{self.config.command_port}")
                self._open_session()
                backoff = self.config.backoff_initial
                self._stream()
            except TrignoError as exc:
                self.errors += 1
                self.last_error = str(exc)
                self._set_state(STATE_DISCONNECTED, f"{exc}; retrying in {backoff:.1f} s")
            finally:
                self._close_session(send_stop=self._stop.is_set())
            if self._stop.wait(backoff):
                break
            backoff = min(2.0 * backoff, self.config.backoff_max)
        self._set_state(STATE_STOPPED, "")

    def query(self, command: str, timeout: float | None = None) -> tuple[bool, str]:
        """Pass one SDK command through; (False, reason) when refused or not connected."""
        if not self.client.connected:
            return False, f"not connected to the base station ({self.state_detail or self.state})"
        try:
            reply = self.client.exchange(command, timeout)
        except (TrignoError, ValueError) as exc:
            return False, str(exc)
        return reply not in (REPLY_INVALID, REPLY_CANNOT_COMPLETE), reply

    # -- one session ---------------------------------------------------------------------------
    def _set_state(self, state: str, detail: str) -> None:
        changed = state != self.state or detail != self.state_detail
        self.state, self.state_detail = state, detail
        if changed and self.on_state is not None:
            self.on_state(state, detail)

    def _open_session(self) -> None:
        cfg = self.config
        client = self.client
        banner = client.connect()
        self._try(client.stop)  # a previous client may have left it streaming
        if cfg.backwards_compatibility is not None:
            client.set_backwards_compatibility(cfg.backwards_compatibility)
        if cfg.upsample is not None:
            client.set_upsample(cfg.upsample)
        self._try(lambda: client.set_endianness(cfg.little_endian))
        interval = self._try(client.frame_interval) or FRAME_INTERVAL
        emg_spf = self._try(lambda: client.max_samples("EMG")) or round(cfg.emg_rate * interval)
        aux_spf = self._try(lambda: client.max_samples("AUX")) or round(cfg.aux_rate * interval)
        sensors: dict[int, SensorInfo] = {}
        for n in cfg.sensors:
            paired = bool(self._try(lambda n=n: client.sensor_paired(n)))
            info = SensorInfo(n, paired)
            if paired:
                info.type = self._try(lambda n=n: client.sensor_type(n)) or ""
                info.mode = self._try(lambda n=n: client.sensor_mode(n))
            sensors[n] = info
        names: list[str] = []
        if cfg.emg_stream:
            names.append(cfg.emg_stream)
        if cfg.acc:
            names.append("acc")
        aux_modes = IMU_MODES | ORIENTATION_MODES
        if cfg.imu == "on" or (cfg.imu == "auto" and any(s.mode in aux_modes for s in sensors.values())):
            names.append("im_aux")
        streams: dict[str, tuple[float, int]] = {}
        byteorder = "<" if cfg.little_endian else ">"
        for name in names:
            spec = STREAMS[name]
            spf = emg_spf if spec.kind == "emg" else aux_spf
            rate = spf / interval
            streams[name] = (rate, spf)
            conn = DataConnection(spec, cfg.host, cfg.ports[name], byteorder)
            conn.connect(cfg.connect_timeout)
            self._connections.append(conn)
            tracker = self.trackers.get(name)
            if tracker is None:
                tracker = cfg.tracker(rate, spf)
                self.trackers[name] = tracker
                self.stats[name] = StreamStats()
            tracker.set_rate(rate, spf)
            tracker.new_session()
            self._bad_reads[name] = 0
        client.start(cfg.start_timeout)
        self.sessions += 1
        self.session = SessionInfo(banner, interval, streams, sensors)
        if self.on_session is not None:
            self.on_session(self.session)
        self._set_state(STATE_STREAMING, f"session {self.sessions}: {', '.join(names)}")

    def _try(self, call):
        """Optional settings and queries: a refusal leaves the default, a dead link still raises."""
        try:
            return call()
        except TrignoCommandError:
            return None

    def _stream(self) -> None:
        cfg = self.config
        client = self.client
        stopped = False
        while not self._stop.is_set():
            readers: list = list(self._connections)
            if not client.busy and client.connected:
                readers.append(client)
            try:
                ready, _, _ = select.select(readers, [], [], 0.1)
            except (OSError, ValueError):
                ready = []
            self._read_ready([item for item in ready if isinstance(item, DataConnection)])
            if not client.connected:
                raise TrignoError(f"command port lost: {client.failure or 'closed'}")
            events = client.poll()
            if ASYNC_STOPPED in events:
                if cfg.resume_after_stopped:
                    raise TrignoError("the base station reported STOPPED; restarting the session")
                stopped = True
                self._set_state(STATE_STOPPED_BY_BASE, "the base station reported STOPPED")
            if stopped:
                continue
            idle = (
                time.monotonic() - max(c.last_data for c in self._connections) if self._connections else 0.0
            )
            if idle > cfg.reconnect_after_stall:
                raise TrignoTimeoutError(f"no data for {idle:.1f} s")
            if idle > cfg.stall_timeout:
                self._set_state(STATE_STALLED, f"no data for more than {cfg.stall_timeout:.1f} s")
            elif self.state == STATE_STALLED:
                self._set_state(STATE_STREAMING, "data resumed after a stall")

    def _read_ready(self, conns: list[DataConnection]) -> None:
        """Drain every ready port, each timed once its socket is empty, and only then hand data out.

        A read takes everything there when it runs, which can include a frame that came in after
        select returned. Timed at the wake-up, such a read would claim its last frame arrived before
        it was sent, and the sample clock, which trusts early data, would move a whole frame early
        for seconds; timed after a callback that ran before it, every read of the port would be late.
        """
        taken: list[tuple[str, np.ndarray, float]] = []
        failure: TrignoError | None = None
        for conn in conns:
            try:
                rows, _ = conn.read_available()
            except DataPortClosedError as exc:
                rows, failure = exc.rows, failure or exc
            except TrignoError as exc:
                failure = failure or exc
                continue
            taken.append((conn.spec.name, rows, time.time()))
        for name, rows, arrival in taken:
            self._deliver(name, rows, arrival)
        if failure is not None:
            raise failure

    def _deliver(self, name: str, rows: np.ndarray, arrival: float, final: bool = False) -> None:
        tracker = self.trackers[name]
        held = self._held.setdefault(name, [])
        releases = []
        if len(rows):
            held.append(rows)
            releases = tracker.push(len(rows), arrival)
        if final:
            releases += tracker.flush()
        stats = self.stats[name]
        stats.received, stats.dropped, stats.gaps = tracker.received, tracker.dropped, tracker.gaps
        stats.rate = tracker.rate
        limit = self.config.emg_range if STREAMS[name].kind == "emg" else self.config.aux_limit
        for first, missed in releases:
            chunk = held.pop(0)
            bad = count_implausible(chunk)
            if bad:
                stats.misaligned += bad
                self._bad_reads[name] += 1
                if self._bad_reads[name] >= self.config.realign_after:
                    held.clear()
                    raise TrignoError(
                        f"{name} stream misaligned ({bad} implausible samples); restarting to realign"
                    )
                continue
            rows_beyond, beyond = out_of_range(chunk, limit)
            if rows_beyond:
                self._count_out_of_range(stats, rows_beyond, beyond)
                continue
            self._bad_reads[name] = 0
            self.on_samples(name, first, chunk, tracker.stamp(first), missed)

    @staticmethod
    def _count_out_of_range(stats: StreamStats, rows: int, beyond: np.ndarray) -> None:
        """A read with values beyond the range is withheld whole, as a misaligned one is."""
        stats.out_of_range += rows
        for channel in np.flatnonzero(beyond):
            stats.out_of_range_channels[int(channel)] = (
                stats.out_of_range_channels.get(int(channel), 0) + int(beyond[channel]))

    def _drain(self) -> None:
        """A session ends: take the whole samples still buffered, and count a partial last one."""
        for conn in self._connections:
            if not conn.connected:
                continue
            try:
                rows, _ = conn.read_available()
            except DataPortClosedError as exc:
                rows = exc.rows
            except TrignoError:
                continue
            with contextlib.suppress(TrignoError):
                self._deliver(conn.spec.name, rows, time.time())
        arrival = time.time()
        for name in list(self._held):
            with contextlib.suppress(TrignoError):
                self._deliver(name, np.empty((0, 0), dtype=np.float32), arrival, final=True)

    def _close_session(self, send_stop: bool) -> None:
        if not send_stop:
            self._drain()
        if send_stop and self.client.connected:
            with contextlib.suppress(TrignoError):
                self.client.stop(self.config.stop_timeout)
        for conn in self._connections:
            dropped = conn.close()
            if dropped:
                self.stats[conn.spec.name].partial_bytes += dropped
        self._connections = []
        self.client.close()
