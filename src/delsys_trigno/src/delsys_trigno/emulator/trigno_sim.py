"""Emulator of the Trigno Control Utility's SDK server, on loopback (or any address).

It speaks the command grammar of the SDK (banner, CR/LF CR/LF framing, OK / INVALID COMMAND /
CANNOT COMPLETE, the asynchronous STOPPED) and, after START, streams little-endian float32 frames every
13.5 ms, paced against its own sample clock (time of sample k = start + k / rate), which tests
compare with the client's stamps. Faults can be injected at run time.

Run it without ROS:  rosrun delsys_trigno trigno_emulator --help
"""

from __future__ import annotations

import contextlib
import selectors
import socket
import threading
import time
from typing import Callable, Mapping, Sequence

import numpy as np

from delsys_trigno.emulator.codec import CommandFramer, encode_reply, encode_stopped
from delsys_trigno.emulator.grammar import PROTOCOL_VERSION, CommandGrammar
from delsys_trigno.emulator.sensors import SimSensor
from delsys_trigno.emulator.sim_signal import make_signal
from delsys_trigno.emulator.streaming import FrameStreaming
from delsys_trigno.protocol import (
    AUX_SAMPLES_PER_FRAME,
    BANNER_PREFIX,
    EMG_SAMPLES_PER_FRAME,
    EMG_SAMPLES_PER_FRAME_NATIVE,
    FRAME_INTERVAL,
    REPLY_OK,
    SENSOR_COUNT,
    STREAMS,
)

SEND_TIMEOUT = 2.0
SPLIT_PAUSES = 3  # pauses per split write


class _Client:
    def __init__(self, sock: socket.socket, stream: str) -> None:
        self.sock = sock
        self.stream = stream  # "command" or a data stream name
        self.framer = CommandFramer()


class TrignoSim(CommandGrammar, FrameStreaming):
    """The emulated TCU. Ports of 0 pick free ephemeral ports (see `ports` after `start()`).

    Its command grammar (grammar.py) and its streaming (streaming.py) are parts of it kept in modules
    of their own; this module holds its state, its lifecycle, the controls and faults, and the network.
    """

    def __init__(
        self,
        host: str = "127.0.0.1",
        command_port: int = 0,
        ports: Mapping[str, int] | None = None,
        sensors: Sequence[SimSensor] | None = None,
        signal: str = "synthetic",
        signal_config: Mapping | None = None,
        signal_path: str = "",
        frame_interval: float = FRAME_INTERVAL,
        start_delay: float = 0.0,
        banner: str = f"{BANNER_PREFIX} {PROTOCOL_VERSION} ",
        seed: int = 0,
    ) -> None:
        self.host = host
        self._requested = {"command": command_port}
        self._requested.update({name: 0 for name in STREAMS})
        self._requested.update(dict(ports or {}))
        self.sensors = list(sensors) if sensors is not None else [SimSensor() for _ in range(SENSOR_COUNT)]
        if len(self.sensors) != SENSOR_COUNT:
            raise ValueError(f"the base station has {SENSOR_COUNT} sensor slots")
        self.frame_interval = frame_interval
        self.start_delay = start_delay
        self.banner = banner
        self._signal_args = (signal, signal_config, signal_path)
        self.signal = make_signal(signal, EMG_SAMPLES_PER_FRAME / frame_interval, signal_config, signal_path)
        self._rng = np.random.default_rng(seed)
        self.ports: dict[str, int] = {}
        # The base station as it powers on: its settings on, no trigger armed, not streaming.
        self.backwards_compatibility = self.upsample = self.little_endian = True
        self.trigger_start = self.trigger_stop_armed = self.streaming = False
        # The acquisition clock runs from the first START on, whether or not anyone is connected:
        # frame f is acquired at clock_start + (f + 1) x frame_interval, and a session starts on a frame.
        self.clock_start: float | None = None  # time.time() of sample 0 of frame 0
        self.session_frame = 0  # the frame of the acquisition clock the current session started with
        self.session_start = 0.0  # time.time() of the first sample of the current session
        self.sessions = 0
        self.frames = 0
        self.frames_sent: dict[str, int] = {name: 0 for name in STREAMS}  # written to clients, per stream
        self.commands: list[str] = []
        self.on_start: Callable[[float], None] | None = None  # called with session_start at each START
        self._lock = threading.RLock()
        self._wake = threading.Condition(self._lock)
        self._listeners: dict[str, socket.socket] = {}
        self._clients: list[_Client] = []
        self._selector: selectors.BaseSelector | None = None
        self._running = False
        self._threads: list[threading.Thread] = []
        # faults
        self._split_max = 0
        self._split_delay = 0.0
        self._stall_until = 0.0
        self._stall_drop = False
        self._backlog: dict[str, list[bytes]] = {}
        self._short_write: str | None = None
        self._corrupt: dict[str, int] = {}
        self._injected: list[bytes] = []
        self._close_at: int | None = None
        self._absurd: tuple[float, tuple[int, ...], float] | None = None  # (until, sensors, volts)

    # -- lifecycle -----------------------------------------------------------------------------
    def start(self) -> TrignoSim:
        self._selector = selectors.DefaultSelector()
        for name, port in self._requested.items():
            sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.bind((self.host, int(port)))
            sock.listen(4)
            sock.setblocking(False)
            self._listeners[name] = sock
            self.ports[name] = sock.getsockname()[1]
            self._selector.register(sock, selectors.EVENT_READ, ("listen", name))
        self._running = True
        for target, name in ((self._serve, "trigno-sim-server"), (self._pace, "trigno-sim-stream")):
            thread = threading.Thread(target=target, name=name, daemon=True)
            thread.start()
            self._threads.append(thread)
        return self

    def stop(self) -> None:
        with self._lock:
            self._running = False
            self.streaming = False
            self._wake.notify_all()
        for thread in self._threads:
            thread.join(5.0)
        self._threads = []
        with self._lock:
            for client in list(self._clients):
                self._drop(client)
            for sock in self._listeners.values():
                sock.close()
            self._listeners.clear()
        if self._selector is not None:
            self._selector.close()
            self._selector = None

    def __enter__(self) -> TrignoSim:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    @property
    def emg_samples_per_frame(self) -> int:
        native = not (self.upsample or self.backwards_compatibility)
        return EMG_SAMPLES_PER_FRAME_NATIVE if native else EMG_SAMPLES_PER_FRAME

    @property
    def emg_rate(self) -> float:
        return self.emg_samples_per_frame / self.frame_interval

    @property
    def aux_rate(self) -> float:
        return AUX_SAMPLES_PER_FRAME / self.frame_interval

    def sample_time(self, kind: str, index: int) -> float:
        """The emulator's own clock: when sample `index` of the acquisition clock was acquired."""
        rate = self.emg_rate if kind == "emg" else self.aux_rate
        return (self.clock_start or 0.0) + index / rate

    def clients(self, stream: str) -> int:
        with self._lock:
            return sum(1 for c in self._clients if c.stream == stream)

    # -- signal control ------------------------------------------------------------------------
    def set_activation(self, levels: Mapping[int, float]) -> None:
        """Activation 0..1 per sensor number, e.g. {1: 0.8, 2: 0.8} for "biceps active"."""
        self.signal.set_activation(levels)

    def clear_activation(self, sensors: Sequence[int] | None = None) -> None:
        self.signal.clear_activation(sensors)

    def set_roll(self, sensor: int, radians: float | None) -> None:
        self.signal.set_roll(sensor, radians)

    # -- fault injection -----------------------------------------------------------------------
    def close_connections(self) -> None:
        """Drop every client connection, as when the TCU or the network goes down; listening goes on."""
        with self._lock:
            for client in list(self._clients):
                self._drop(client)
            self.streaming = False

    def close_at_frame(self, frame: int) -> None:
        """Drop every connection when `frame` of the acquisition clock is due, so it is never sent.

        The clients then have every sample before frame x samples-per-frame, and nothing after it
        until they start a new session.
        """
        with self._lock:
            self._close_at = int(frame)

    def stall(self, duration: float, drop: bool = False) -> None:
        """Send no data for `duration` s while the sample clock runs on; then either send the backlog
        in one burst (a network stall) or never send those frames (`drop`: data lost)."""
        with self._lock:
            self._stall_until = time.time() + duration
            self._stall_drop = drop

    def split_writes(self, max_chunk: int = 0, delay: float = 0.0005) -> None:
        """Write everything (banner, replies, data) in random pieces of 1..max_chunk bytes; 0 = off."""
        with self._lock:
            self._split_max = int(max_chunk)
            self._split_delay = delay

    def short_write(self, stream: str = "emg") -> None:
        """The next write on `stream` stops inside a sample, then every connection is closed."""
        with self._lock:
            self._short_write = stream

    def corrupt(self, stream: str = "emg", drop_bytes: int = 1) -> None:
        """Lose `drop_bytes` bytes from the next write on `stream`: the stream stays misaligned."""
        with self._lock:
            self._corrupt[stream] = int(drop_bytes)

    def out_of_range(self, sensors: Sequence[int], duration: float, volts: float) -> None:
        """For `duration` s, the EMG of `sensors` reads +-`volts` in turn, beyond any sensor's range."""
        with self._lock:
            self._absurd = (time.time() + duration, tuple(int(s) for s in sensors), float(volts))

    def inject_reply(self, raw: bytes) -> None:
        """The next command is answered with exactly these bytes instead of its reply."""
        with self._lock:
            self._injected.append(bytes(raw))

    def trigger_stop(self) -> None:
        """Stop streaming as a stop trigger would, pushing the asynchronous STOPPED to clients."""
        with self._lock:
            self.streaming = False
            for client in list(self._clients):
                if client.stream == "command":
                    self._send(client, encode_stopped())

    # -- network -------------------------------------------------------------------------------
    def _serve(self) -> None:
        while self._running:
            selector = self._selector
            if selector is None:
                return
            try:
                events = selector.select(0.05)
            except (OSError, ValueError):
                continue
            for key, _ in events:
                kind, payload = key.data
                if kind == "listen":
                    self._accept(payload)
                else:
                    self._receive(payload)

    def _accept(self, name: str) -> None:
        try:
            sock, _ = self._listeners[name].accept()
        except (OSError, KeyError):
            return
        sock.setblocking(True)
        sock.settimeout(SEND_TIMEOUT)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        client = _Client(sock, name)
        with self._lock:
            self._clients.append(client)
            assert self._selector is not None
            self._selector.register(sock, selectors.EVENT_READ, ("client", client))
            if name == "command":
                self._send(client, encode_reply(self.banner))

    def _receive(self, client: _Client) -> None:
        try:
            sock = client.sock
            sock.setblocking(False)
            data = sock.recv(4096)
            sock.settimeout(SEND_TIMEOUT)
        except BlockingIOError:
            client.sock.settimeout(SEND_TIMEOUT)
            return
        except OSError:
            data = b""
        with self._lock:
            if not data:
                self._drop(client)
                if not any(c.stream == "command" for c in self._clients):
                    self.streaming = False
                return
            if client.stream != "command":
                return
            for command in client.framer.feed(data):
                self.commands.append(command)
                reply = self.respond(command)
                if self._injected:
                    self._send(client, self._injected.pop(0))
                else:
                    self._send(client, encode_reply(reply))
                if command.strip().upper() == "QUIT":
                    self._drop(client)
                    return
                if reply == REPLY_OK and command.strip().upper() == "START":
                    self._begin_streaming()

    def _drop(self, client: _Client) -> None:
        if client in self._clients:
            self._clients.remove(client)
        if self._selector is not None:
            with contextlib.suppress(KeyError, ValueError):
                self._selector.unregister(client.sock)
        with contextlib.suppress(OSError):
            client.sock.close()

    def _send(self, client: _Client, data: bytes) -> bool:
        try:
            if self._split_max > 0:
                pos = pauses = 0
                while pos < len(data):
                    size = int(self._rng.integers(1, self._split_max + 1))
                    client.sock.sendall(data[pos : pos + size])
                    pos += size
                    # A few pauses per write make the pieces arrive apart without slowing the stream.
                    if self._split_delay > 0 and pauses < SPLIT_PAUSES and pos < len(data):
                        time.sleep(self._split_delay)
                        pauses += 1
            else:
                client.sock.sendall(data)
            return True
        except OSError:
            self._drop(client)
            return False
