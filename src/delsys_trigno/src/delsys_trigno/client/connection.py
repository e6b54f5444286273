"""Command-port client of the Trigno Control Utility, and the data-port connections.

Every wait has a timeout; every refusal, malformed reply or closed socket becomes a `TrignoError`
naming what was sent and what came back.
"""

from __future__ import annotations

import collections
import contextlib
import errno
import select
import socket
import threading
import time
from typing import Callable

import numpy as np

from delsys_trigno.client.command import (
    ReplyFramer,
    TrignoConnectionError,
    TrignoProtocolError,
    TrignoTimeoutError,
    UnexpectedReplyError,
    check_reply,
    encode_command,
    expect_ok,
    parse_flag,
    parse_number,
)
from delsys_trigno.client.stream import SampleFramer
from delsys_trigno.protocol import BANNER_PREFIX, SENSOR_COUNT, StreamSpec

RECV_BYTES = 65536


def _open(host: str, port: int, timeout: float, what: str) -> socket.socket:
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except OSError as exc:
        raise TrignoConnectionError(f"cannot connect to the {what} port {host}:{port}: {exc}") from None
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return sock


def _sensor(n: int) -> int:
    if not 1 <= int(n) <= SENSOR_COUNT:
        raise ValueError(f"sensor numbers are 1..{SENSOR_COUNT}, got {n!r}")
    return int(n)


class TrignoClient:
    """The command connection: banner, commands, replies and the asynchronous STOPPED.

    Thread-safe: one command exchange at a time. `poll()` lets a streaming loop pick up asynchronous
    messages without stealing a reply that another thread is waiting for.
    """

    def __init__(self, host: str, port: int, timeout: float) -> None:
        self.host = host
        self.port = port
        self.timeout = timeout
        self.banner = ""
        self._sock: socket.socket | None = None
        self._framer = ReplyFramer()
        self._replies: collections.deque[str] = collections.deque()
        self._events: collections.deque[str] = collections.deque()
        self._lock = threading.Lock()
        self._awaiting = False
        self.failure = ""  # why the connection was last closed by an error
        self.unsolicited_replies = 0
        self.on_event: Callable[[str], None] | None = None

    # -- connection ----------------------------------------------------------------------------
    @property
    def connected(self) -> bool:
        return self._sock is not None

    def connect(self) -> str:
        """Open the command port and read the banner; return the banner text."""
        self.close()
        self.failure = ""
        sock = _open(self.host, self.port, self.timeout, "command")
        self._sock = sock
        self._framer = ReplyFramer()
        self._replies.clear()
        try:
            with self._lock:
                self._awaiting = True
                try:
                    banner = self._next_reply("<banner>", self.timeout)
                finally:
                    self._awaiting = False
        except Exception:
            self.close()
            raise
        if not banner.startswith(BANNER_PREFIX):
            self.close()
            raise TrignoProtocolError(
                f"not a Trigno SDK server: banner {banner!r} (expected {BANNER_PREFIX!r}...)"
            )
        self.banner = banner
        return banner

    @property
    def protocol_version(self) -> str:
        return self.banner[len(BANNER_PREFIX) :].strip()

    def close(self) -> None:
        sock, self._sock = self._sock, None
        if sock is not None:
            with contextlib.suppress(OSError):
                sock.close()

    def fileno(self) -> int:
        if self._sock is None:
            raise TrignoConnectionError("the command port is not connected")
        return self._sock.fileno()

    # -- exchanges -----------------------------------------------------------------------------
    def query(self, command: str, timeout: float | None = None) -> str:
        """Send one command and return its reply; INVALID COMMAND / CANNOT COMPLETE raise."""
        return check_reply(command, self.exchange(command, timeout))

    def exchange(self, command: str, timeout: float | None = None) -> str:
        """Send one command and return the raw reply text, whatever it says."""
        packet = encode_command(command)
        with self._lock:
            sock = self._require()
            self._replies.clear()
            try:
                sock.sendall(packet)
            except OSError as exc:
                reason = f"sending {command!r} failed: {exc}"
                self._fail(reason)
                raise TrignoConnectionError(reason) from None
            self._awaiting = True
            try:
                return self._next_reply(command, self.timeout if timeout is None else timeout)
            finally:
                self._awaiting = False

    def command(self, command: str, timeout: float | None = None) -> None:
        """Send a command whose only good answer is OK."""
        expect_ok(command, self.exchange(command, timeout))

    def poll(self) -> list[str]:
        """Read whatever is waiting on the command port without blocking; return new async messages."""
        if self._sock is not None and self._lock.acquire(blocking=False):
            try:
                self._receive(0.0)
            finally:
                self._lock.release()
        events = list(self._events)
        self._events.clear()
        return events

    @property
    def busy(self) -> bool:
        return self._lock.locked()

    def _require(self) -> socket.socket:
        if self._sock is None:
            raise TrignoConnectionError("the command port is not connected")
        return self._sock

    def _fail(self, reason: str) -> None:
        self.failure = reason
        self.close()

    def _next_reply(self, command: str, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        while not self._replies:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                pending = self._framer.pending
                reason = f"no complete reply to {command!r} within {timeout:.1f} s; got {pending[:64]!r}"
                # A late reply would be taken as the answer to the next command: start afresh.
                self._fail(reason)
                raise TrignoTimeoutError(reason)
            self._receive(remaining)
        return self._replies.popleft()

    def _receive(self, timeout: float) -> None:
        sock = self._require()
        try:
            ready, _, _ = select.select([sock], [], [], timeout)
        except (OSError, ValueError) as exc:
            self._fail(f"command port failed: {exc}")
            raise TrignoConnectionError(self.failure) from None
        if not ready:
            return
        try:
            data = sock.recv(RECV_BYTES)
        except OSError as exc:
            self._fail(f"command port failed: {exc}")
            raise TrignoConnectionError(self.failure) from None
        if not data:
            self._fail("the base station closed the command port")
            raise TrignoConnectionError(self.failure)
        try:
            messages = self._framer.feed(data)
        except TrignoProtocolError as exc:
            self._fail(str(exc))
            raise
        for kind, text in messages:
            if kind == "async":
                self._events.append(text)
                if self.on_event is not None:
                    self.on_event(text)
            elif self._awaiting and not self._replies:
                self._replies.append(text)
            else:
                self.unsolicited_replies += 1

    # -- the SDK commands ----------------------------------------------------------------------
    def start(self, timeout: float | None = None) -> None:
        self.command("START", timeout)

    def stop(self, timeout: float | None = None) -> None:
        self.command("STOP", timeout)

    def quit(self) -> None:
        self.command("QUIT")

    def set_backwards_compatibility(self, on: bool) -> None:
        self.command("BACKWARDS COMPATIBILITY %s" % ("ON" if on else "OFF"))

    def backwards_compatibility(self) -> bool:
        return parse_flag("BACKWARDS COMPATIBILITY?", self.exchange("BACKWARDS COMPATIBILITY?"))

    def set_upsample(self, on: bool) -> None:
        self.command("UPSAMPLE %s" % ("ON" if on else "OFF"))

    def upsampling(self) -> bool:
        return parse_flag("UPSAMPLING?", self.exchange("UPSAMPLING?"))

    def set_endianness(self, little: bool) -> None:
        self.command("ENDIAN %s" % ("LITTLE" if little else "BIG"))

    def endianness(self) -> str:
        return self.query("ENDIANNESS?").upper()

    def frame_interval(self) -> float:
        return parse_number("FRAME INTERVAL?", self.exchange("FRAME INTERVAL?"))

    def max_samples(self, kind: str) -> int:
        cmd = f"MAX SAMPLES {kind.upper()}?"
        return int(parse_number(cmd, self.exchange(cmd)))

    def sensor_query(self, n: int, what: str) -> str:
        return self.query(f"SENSOR {_sensor(n)} {what}")

    def sensor_paired(self, n: int) -> bool:
        cmd = f"SENSOR {_sensor(n)} PAIRED?"
        return parse_flag(cmd, self.exchange(cmd))

    def sensor_active(self, n: int) -> bool:
        cmd = f"SENSOR {_sensor(n)} ACTIVE?"
        return parse_flag(cmd, self.exchange(cmd))

    def sensor_type(self, n: int) -> str:
        return self.sensor_query(n, "TYPE?")

    def sensor_mode(self, n: int) -> int:
        cmd = f"SENSOR {_sensor(n)} MODE?"
        return int(parse_number(cmd, self.exchange(cmd)))

    def set_sensor_mode(self, n: int, mode: int) -> str:
        """SETMODE replies differ between servers ("OK" or "SENSOR n SET TO MODE m"); both are accepted."""
        cmd = f"SENSOR {_sensor(n)} SETMODE {int(mode)}"
        reply = self.query(cmd)
        if reply != "OK" and not reply.upper().startswith("SENSOR"):
            raise UnexpectedReplyError(cmd, reply, "OK or SENSOR n SET TO MODE m")
        return reply

    def channel_query(self, n: int, channel: int, what: str) -> str:
        return self.query(f"SENSOR {_sensor(n)} CHANNEL {int(channel)} {what}")

    def channel_rate(self, n: int, channel: int = 1) -> float:
        cmd = f"SENSOR {_sensor(n)} CHANNEL {int(channel)} RATE?"
        return parse_number(cmd, self.exchange(cmd))

    def channel_units(self, n: int, channel: int = 1) -> str:
        return self.channel_query(n, channel, "UNITS?")


class DataConnection:
    """One data port: a socket read without blocking, and a framer that only yields whole samples."""

    def __init__(self, spec: StreamSpec, host: str, port: int, byteorder: str = "<") -> None:
        self.spec = spec
        self.host = host
        self.port = port
        self.framer = SampleFramer(spec.channels, byteorder)
        self._sock: socket.socket | None = None
        self.last_data = 0.0

    def connect(self, timeout: float) -> None:
        self.close()
        self._sock = _open(self.host, self.port, timeout, self.spec.name)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._sock.setblocking(False)
        self.framer.reset()
        self.last_data = time.monotonic()

    def fileno(self) -> int:
        if self._sock is None:
            raise TrignoConnectionError(f"the {self.spec.name} port is not connected")
        return self._sock.fileno()

    @property
    def connected(self) -> bool:
        return self._sock is not None

    def read_available(self) -> tuple[np.ndarray, int]:
        """Drain the socket; return (whole samples, bytes read). Raises when the server closed it."""
        sock = self._sock
        if sock is None:
            raise TrignoConnectionError(f"the {self.spec.name} port is not connected")
        chunks: list[bytes] = []
        closed = False
        while True:
            try:
                data = sock.recv(RECV_BYTES)
            except OSError as exc:
                if exc.errno in (errno.EAGAIN, errno.EWOULDBLOCK):
                    break
                raise TrignoConnectionError(f"the {self.spec.name} port failed: {exc}") from None
            if not data:
                closed = True
                break
            chunks.append(data)
        raw = b"".join(chunks)
        rows = self.framer.feed(raw)
        if raw:
            self.last_data = time.monotonic()
        if closed:
            raise DataPortClosedError(self.spec.name, rows, self.framer.partial_bytes)
        return rows, len(raw)

    def close(self) -> int:
        """Close; return the bytes of a partial last sample that had to be discarded."""
        sock, self._sock = self._sock, None
        if sock is not None:
            with contextlib.suppress(OSError):
                sock.close()
        return self.framer.reset()


class DataPortClosedError(TrignoConnectionError):
    """The server closed a data port; `rows` are the whole samples that arrived before the close."""

    def __init__(self, stream: str, rows: np.ndarray, partial_bytes: int) -> None:
        detail = f" inside a sample ({partial_bytes} bytes of it discarded)" if partial_bytes else ""
        super().__init__(f"the base station closed the {stream} port{detail}")
        self.stream = stream
        self.rows = rows
        self.partial_bytes = partial_bytes
