"""Reading a CyberGlove on a serial port with pyserial: set-up, polled or streamed records, stop.

The reader owns the port and nothing else; it raises the glove's errors (``SampleError``,
``GloveUnpluggedError``), ``NoReplyError`` for a silent port and ``ProtocolError`` for bytes that are not a
record, after which it has already re-synchronised on the next record.
"""

from __future__ import annotations

import errno
import time
from dataclasses import dataclass
from typing import Any, Callable

import serial

from cyberglove.glove import protocol
from cyberglove.glove.protocol import NoReplyError, ProtocolError, Record

POLL, STREAM = "poll", "stream"
# pyserial's `exclusive` lock (flock LOCK_EX | LOCK_NB) refused: another process holds the port
_LOCK_REFUSED = (errno.EAGAIN, errno.EWOULDBLOCK)


class PortBusyError(serial.SerialException):
    """Another process holds the glove's serial port: one reader per port."""


@dataclass(frozen=True)
class ReaderSettings:
    port: str
    baud_rate: int = protocol.BAUD_RATE
    rate: float = 100.0  # glove sample rate [Hz]
    mode: str = STREAM  # "stream" (S, the glove paces) or "poll" (G at `rate`)
    status_byte: bool = True
    timeout: float = 0.5  # [s] a reply slower than this is NoReplyError

    def __post_init__(self) -> None:
        if self.mode not in (POLL, STREAM):
            raise ValueError(f"glove mode must be {POLL!r} or {STREAM!r}, got {self.mode!r}")
        if not 0.1 <= self.rate <= 1000.0:
            raise ValueError(f"glove rate must be within 0.1-1000 Hz, got {self.rate!r}")
        if not self.timeout > 0:
            raise ValueError(f"glove timeout must be positive, got {self.timeout!r}")


@dataclass(frozen=True)
class GloveInfo:
    sensors: int
    wrist_toggle: bool
    period: float  # [s]


class GloveReader:
    def __init__(self, settings: ReaderSettings, open_port: Callable[..., Any] = serial.serial_for_url,
                 clock: Callable[[], float] = time.monotonic,
                 holder: Callable[[str], str | None] | None = None) -> None:
        """``holder(port)`` names the process holding a locked port (the ROS node passes
        bento_common's lookup; the stand-alone bridge server has none and says "another process")."""
        self.settings = settings
        self._holder = holder
        self._open_port = open_port
        self._clock = clock
        self._port: Any = None
        self._streaming = False
        self._next_poll = 0.0
        self.info: GloveInfo | None = None

    # -- set-up and shutdown ------------------------------------------------------------------------------

    def open(self) -> GloveInfo:
        """Open the port, stop any stream left running, ask the sensor count and set period and status."""
        s = self.settings
        self._port = self._open_exclusive()
        self._port.write(protocol.STOP)
        self._drain()
        sensors = protocol.parse_sensor_count(self._query(protocol.QUERY_SENSORS, 4))
        wrist = protocol.parse_wrist(self._query(protocol.QUERY_WRIST, 3))
        period_cmd = protocol.period_command(s.rate)
        self._ascii(period_cmd)
        self._ascii(protocol.status_command(s.status_byte))
        self.info = GloveInfo(sensors, wrist, protocol.period_of(period_cmd))
        if s.mode == STREAM:
            self._port.reset_input_buffer()
            self._port.write(protocol.STREAM)
            self._streaming = True
        self._next_poll = self._clock()
        return self.info

    def _open_exclusive(self) -> Any:
        """The port, locked against a second reader (pyserial's ``exclusive``; a URL is not locked)."""
        s = self.settings
        exclusive = {} if "://" in s.port else {"exclusive": True}
        try:
            return self._open_port(s.port, baudrate=s.baud_rate, timeout=s.timeout, write_timeout=s.timeout,
                                   **exclusive)
        except serial.SerialException as error:
            if error.errno not in _LOCK_REFUSED:
                raise
            who = self._holder(s.port) if self._holder is not None else None
            raise PortBusyError(f"{s.port} is in use by {who or 'another process'}: one glove reader per "
                                f"port; stop it first, or give this reader another port") from None

    def close(self) -> None:
        """Stop a running stream and close the port; safe to call twice and after a lost port."""
        port, self._port = self._port, None
        if port is None:
            return
        try:
            if self._streaming:
                port.write(protocol.STOP)
                port.flush()
        except (OSError, serial.SerialException):
            pass
        finally:
            self._streaming = False
            port.close()

    # -- samples ------------------------------------------------------------------------------------------

    def read(self) -> Record:
        """The next record: polled at the configured rate, or the next one the glove streams."""
        if self._port is None or self.info is None:
            raise RuntimeError("the glove port is not open")
        if self._streaming:
            return self._read_record(protocol.STREAM)
        delay = self._next_poll - self._clock()
        if delay > 0:
            time.sleep(delay)
        self._next_poll = max(self._next_poll + self.info.period, self._clock() - self.info.period)
        self._port.write(protocol.READ_ONCE)
        return self._read_record(protocol.READ_ONCE)

    def _read_record(self, letter: bytes) -> Record:
        assert self.info is not None
        length = protocol.record_length(self.info.sensors, self.settings.status_byte)
        frame = self._read_exact(length)
        try:
            if frame[-1] == protocol.ERROR_MARK and frame[0:1] == letter:
                raise protocol.error_for(self._read_exact(1)[0])
            return protocol.parse_record(frame, letter, self.info.sensors, self.settings.status_byte)
        except ProtocolError:
            self._resync(letter, frame)
            raise

    def _resync(self, letter: bytes, frame: bytes) -> None:
        """After a bad frame: polled, drop whatever else is pending; streamed, skip to the next NUL."""
        if not self._streaming:
            self._drain()
            return
        if frame[-1] == protocol.NUL:
            return
        while True:
            byte = self._port.read(1)
            if not byte:
                raise NoReplyError("the glove stopped streaming while re-synchronising")
            if byte[0] == protocol.NUL:
                return

    # -- port access --------------------------------------------------------------------------------------

    def _read_exact(self, count: int) -> bytes:
        data = self._port.read(count)
        if len(data) != count:
            raise NoReplyError(f"the glove sent {len(data)} of {count} bytes in {self.settings.timeout:g} s")
        return bytes(data)

    def _query(self, command: bytes, reply_length: int) -> bytes:
        self._port.reset_input_buffer()
        self._port.write(command)
        return self._read_exact(reply_length)

    def _ascii(self, command: bytes) -> None:
        """Send an ASCII command and take its echo (up to the CR) if the glove sends one."""
        self._port.reset_input_buffer()
        self._port.write(command)
        self._port.read_until(b"\r", len(command) + 8)

    def _drain(self) -> None:
        """Read until the port is quiet for one timeout: a stopped stream may still be in flight."""
        while self._port.read(256):
            pass
        self._port.reset_input_buffer()
