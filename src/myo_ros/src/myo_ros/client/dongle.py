"""The BLED112 dongle over a serial port: commands that are answered or time out, events dispatched.

The public drivers block forever on a dongle that does not answer; here every wait has a deadline
and a dead port (unplugged dongle, closed pseudo-terminal) wakes every waiter with the reason.
A reader thread owns the port's input: it frames packets, hands responses to the one command
waiting for them, fulfils registered event expectations, and passes every event with its arrival
time to the event handler.
"""

from __future__ import annotations

import contextlib
import threading
import time
from typing import Callable

import serial

from bento_common.ports.serial_lock import PortLock
from myo_ros.client import bgapi
from myo_ros.client.bgapi import Packet

READ_TIMEOUT = 0.05  # [s] how long one read blocks, so the reader notices stop() promptly
BLED112_USB = (0x2458, 0x0001)  # Bluegiga vendor and product id


def find_bled112() -> str:
    """The device of the first BLED112 plugged in, or "" (a pseudo-terminal is never found)."""
    from serial.tools.list_ports import comports

    for port in sorted(comports(), key=lambda p: p.device):
        if (port.vid, port.pid) == BLED112_USB:
            return port.device
    return ""


class DongleError(RuntimeError):
    """The dongle cannot be used: the port failed, or a command was refused."""


class DongleTimeoutError(DongleError):
    """The dongle did not answer in time (silent dongle, armband out of range)."""


EventHandler = Callable[[Packet, float], None]


class _Expectation:
    def __init__(self, key: tuple, match: Callable[[Packet], bool] | None) -> None:
        self.key = key
        self.match = match
        self.packet: Packet | None = None


class Dongle:
    def __init__(self, port: str, on_event: EventHandler | None = None,
                 clock: Callable[[], float] = time.time) -> None:
        self.port = port
        self.on_event = on_event
        self.clock = clock
        self.framer = bgapi.Framer()
        self._serial: serial.Serial | None = None
        self._lock = PortLock(port)
        self._reader: threading.Thread | None = None
        self._running = threading.Event()
        self._cond = threading.Condition()
        self._response: Packet | None = None
        self._awaiting: tuple | None = None
        self._expectations: list[_Expectation] = []
        self._write_lock = threading.Lock()
        self.failure: str | None = None
        self.bytes_received = 0
        self.unexpected_responses = 0

    def open(self) -> None:
        try:
            self._lock.acquire()  # PortInUseError (a StartupError) when another driver holds the dongle
            # The BLED112 is USB CDC: the baud rate is ignored; a pseudo-terminal ignores DTR/RTS.
            self._serial = serial.Serial(self.port, baudrate=115200, timeout=READ_TIMEOUT)
        except (serial.SerialException, OSError) as error:
            self._lock.release()
            raise DongleError(f"cannot open {self.port}: {error}") from error
        self.failure = None
        self._running.set()
        self._reader = threading.Thread(target=self._read_loop, name=f"bled112 {self.port}", daemon=True)
        self._reader.start()

    def close(self) -> None:
        self._running.clear()
        if self._reader is not None and self._reader is not threading.current_thread():
            self._reader.join(timeout=2.0)
        if self._serial is not None:
            with contextlib.suppress(serial.SerialException, OSError):
                self._serial.close()
        self._serial = None
        self._lock.release()
        with self._cond:
            self.failure = self.failure or "closed"
            self._cond.notify_all()

    @property
    def alive(self) -> bool:
        return self._running.is_set() and self.failure is None

    # --- commands ------------------------------------------------------------------------------

    def command(self, packet: bytes, timeout: float, check: bool = True) -> Packet:
        """Send one command and return its response; DongleTimeoutError when none comes within `timeout`."""
        key = (packet[2], packet[3])
        with self._cond:
            self._raise_if_failed()
            self._response = None
            self._awaiting = key
        self._write(packet)
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._response is None:
                self._raise_if_failed()
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    self._awaiting = None
                    raise DongleTimeoutError(f"no response to command {key} within {timeout:g} s")
                self._cond.wait(remaining)
            response, self._response, self._awaiting = self._response, None, None
        if check and bgapi.result_of(response):
            raise DongleError(f"command {key} failed with result 0x{bgapi.result_of(response):04x}")
        return response

    def expect(self, key: tuple, match: Callable[[Packet], bool] | None = None) -> _Expectation:
        """Register interest in an event before sending the command that causes it."""
        expectation = _Expectation(key, match)
        with self._cond:
            self._expectations.append(expectation)
        return expectation

    def wait(self, expectation: _Expectation, timeout: float, what: str) -> Packet:
        deadline = time.monotonic() + timeout
        with self._cond:
            try:
                while expectation.packet is None:
                    self._raise_if_failed()
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        raise DongleTimeoutError(f"no {what} within {timeout:g} s")
                    self._cond.wait(remaining)
                return expectation.packet
            finally:
                if expectation in self._expectations:
                    self._expectations.remove(expectation)

    def _raise_if_failed(self) -> None:
        if self.failure is not None:
            raise DongleError(f"{self.port}: {self.failure}")

    def _write(self, data: bytes) -> None:
        port = self._serial
        if port is None:
            raise DongleError(f"{self.port}: not open")
        try:
            with self._write_lock:
                port.write(data)
        except (serial.SerialException, OSError) as error:
            self._fail(f"write failed: {error}")
            raise DongleError(f"{self.port}: write failed: {error}") from error

    # --- the reader ------------------------------------------------------------------------------

    def _fail(self, reason: str) -> None:
        with self._cond:
            if self.failure is None:
                self.failure = reason
            self._cond.notify_all()

    def _read_loop(self) -> None:
        port = self._serial
        while self._running.is_set():
            try:
                data = port.read(max(1, port.in_waiting))
            except (serial.SerialException, OSError, TypeError) as error:
                # TypeError: pyserial's read on a port closed under it.
                if self._running.is_set():
                    self._fail(f"the port failed: {error}")
                return
            if not data:
                continue
            arrival = self.clock()
            self.bytes_received += len(data)
            for packet in self.framer.feed(data):
                self._dispatch(packet, arrival)

    def _dispatch(self, packet: Packet, arrival: float) -> None:
        if packet.kind == bgapi.COMMAND:
            with self._cond:
                if self._awaiting == packet.key and self._response is None:
                    self._response = packet
                    self._cond.notify_all()
                else:
                    self.unexpected_responses += 1
            return
        with self._cond:
            for expectation in self._expectations:
                if expectation.packet is None and expectation.key == packet.key and (
                        expectation.match is None or expectation.match(packet)):
                    expectation.packet = packet
                    self._cond.notify_all()
                    break
        if self.on_event is not None:
            try:
                self.on_event(packet, arrival)
            except Exception as error:  # a consumer's bug must not kill the reader unseen
                self._fail(f"handling {packet} failed: {error!r}")
