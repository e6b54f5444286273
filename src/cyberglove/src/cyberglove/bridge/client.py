"""The bridge client: connects to a cyberglove_server, streams, and reconnects with backoff.

It runs its own thread and hands each sample record to ``on_sample`` with the local time it
arrived. The server's session description (protocol version, sensor names, rate, calibration id)
is kept in ``info``; ``stats`` counts what diagnostics report. Standard library only.
"""

from __future__ import annotations

import contextlib
import socket
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable

from cyberglove.bridge import protocol
from cyberglove.bridge.protocol import EndRecord, ReplyError, SampleRecord, StatusRecord
from cyberglove.sample import SAMPLE_ERROR

MAX_REPLY = 16384


@dataclass(frozen=True)
class ClientSettings:
    host: str
    port: int = protocol.DEFAULT_PORT
    duration: float = 0.0  # [s] experiment time; 0 streams until stopped
    port_file: str = ""  # read the port from this file before each connection (a server on port 0)
    connect_timeout: float = 2.0
    receive_timeout: float = 3.0  # [s] silence that means a lost server (it beats each second)
    retry_initial: float = 0.25
    retry_max: float = 5.0

    def __post_init__(self) -> None:
        if not (self.duration >= 0.0):
            raise ValueError(f"duration must be 0 or more seconds, got {self.duration!r}")
        if not 0 <= self.port <= 65535:
            raise ValueError(f"port must be 0-65535, got {self.port!r}")
        if not (self.receive_timeout > 1.0 and self.connect_timeout > 0 and 0 < self.retry_initial
                <= self.retry_max):
            raise ValueError("receive_timeout must exceed 1 s; timeouts and retry delays must be positive")


class BridgeClient:
    def __init__(self, settings: ClientSettings, on_sample: Callable[[SampleRecord, float], None],
                 on_event: Callable[[str, str], None] = lambda kind, text: None,
                 clock: Callable[[], float] = time.time) -> None:
        """``on_event(kind, text)``: kinds connected, session, status, end, lost, finished."""
        self.settings = settings
        self.on_sample = on_sample
        self.on_event = on_event
        self._clock = clock
        self.info: dict[str, Any] = {}
        self.condition = -1
        self.stats = {"connects": 0, "samples": 0, "gaps": 0, "missing": 0, "corrupt": 0,
                      "skipped_bytes": 0, "sample_errors": 0, "out_of_range": 0}
        self.finished = threading.Event()
        self._stop = threading.Event()
        self._sock: socket.socket | None = None
        self._thread = threading.Thread(target=self._run, name="bridge-client", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self, timeout: float = 3.0) -> None:
        """Send ``stop`` if streaming, close, and end the thread."""
        self._stop.set()
        sock = self._sock
        if sock is not None:
            with contextlib.suppress(OSError):
                sock.sendall(protocol.STOP_LINE)
            with contextlib.suppress(OSError):
                sock.shutdown(socket.SHUT_RDWR)
        self._thread.join(timeout)

    @property
    def address(self) -> str:
        return f"{self.settings.host}:{self.settings.port}"

    def _port(self) -> int:
        if not self.settings.port_file:
            return self.settings.port
        with open(self.settings.port_file) as stream:
            return int(stream.read().strip())

    def _run(self) -> None:
        delay = self.settings.retry_initial
        while not self._stop.is_set():
            try:
                streamed = self._session()
            except (OSError, ValueError, ReplyError) as error:
                streamed = False
                if not self._stop.is_set():
                    self.on_event("lost", f"{self.settings.host}: {error}")
            finally:
                sock, self._sock = self._sock, None
                if sock is not None:
                    sock.close()
            if self.finished.is_set() or self._stop.is_set():
                break
            if streamed:
                delay = self.settings.retry_initial
            if self._stop.wait(delay):
                break
            delay = min(delay * 2.0, self.settings.retry_max)

    def _session(self) -> bool:
        """One connection: connect, stream until it ends; True when at least one record came."""
        s = self.settings
        sock = socket.create_connection((s.host, self._port()), timeout=s.connect_timeout)
        self._sock = sock
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.settimeout(s.receive_timeout)
        self.stats["connects"] += 1
        sock.sendall(protocol.connect_line(s.duration))
        line, rest = self._read_line(sock)
        self.info = protocol.parse_reply(line)
        self.on_event("session", f"{protocol.PROTOCOL_NAME} v{self.info['version']} at "
                                 f"{self.info.get('rate')} Hz, calibration {self.info.get('calibration')}")
        decoder = protocol.RecordDecoder()
        expected: int | None = None
        got_any = False
        data = rest
        while not self._stop.is_set():
            for record in decoder.feed(data):
                got_any = True
                if expected is not None and record.seq != expected:
                    missing = (record.seq - expected) & 0xFFFFFFFF
                    self.stats["gaps"] += 1
                    self.stats["missing"] += missing
                expected = (record.seq + 1) & 0xFFFFFFFF
                if isinstance(record, SampleRecord):
                    self.stats["samples"] += 1
                    if record.flags & protocol.FLAG_OUT_OF_RANGE:
                        self.stats["out_of_range"] += 1
                    self.on_sample(record, self._clock())
                elif isinstance(record, StatusRecord):
                    if record.condition == SAMPLE_ERROR:
                        self.stats["sample_errors"] += 1
                    self.condition = record.condition
                    self.on_event("status", record.text)
                elif isinstance(record, EndRecord):
                    return self._ended(record)
            self.stats["corrupt"] = decoder.bad_records
            self.stats["skipped_bytes"] = decoder.skipped_bytes
            try:
                data = sock.recv(65536)
            except socket.timeout:
                raise OSError(f"nothing received for {s.receive_timeout:g} s") from None
            if not data:
                raise OSError("the server closed the connection")
        return got_any

    def _ended(self, record: EndRecord) -> bool:
        reason = protocol.END_REASONS.get(record.reason, f"reason {record.reason}")
        self.on_event("end", f"stream ended: {reason} after {record.samples_sent} samples")
        if record.reason in (protocol.END_DURATION, protocol.END_STOPPED):
            self.finished.set()
            self.on_event("finished", reason)
        return True

    def _read_line(self, sock: socket.socket) -> tuple:
        buffer = b""
        while b"\n" not in buffer:
            chunk = sock.recv(4096)
            if not chunk:
                raise OSError("the server closed the connection before replying")
            buffer += chunk
            if len(buffer) > MAX_REPLY:
                raise ReplyError("the server's reply line is too long")
        end = buffer.index(b"\n") + 1
        return buffer[:end], buffer[end:]
