"""GloveSim: a CyberTouch II on a pseudo-terminal, answering the serial command set.

The glove samples its hand at the configured period; ``G`` returns the newest sample, ``S`` streams
one record per period until ``^C``. Each sensor is a linear bend sensor: the joint angle maps to a
0..1 reading over the sensor's range (``sensor_ranges``), then to a byte 1..254. Faults:
``unplugged`` (every record ends ``e g``), ``sample_error`` (the next N records end ``e s``),
``silent`` (nothing is answered), ``corrupt`` (the next N records carry a 0 data byte).
"""

from __future__ import annotations

import contextlib
import os
import select
import termios
import threading
import time
import tty
from typing import Mapping, Sequence

from cyberglove.emulator import serial_codec
from cyberglove.emulator.hand import HeldHand, RecordedHand, SyntheticHand
from cyberglove.joints import joint_names

FAULTS = ("none", "unplugged", "sample_error", "silent", "corrupt")
DEFAULT_PERIOD = 1152 / 115200.0  # the glove's power-on period: 100 Hz
DEFAULT_RANGE = (-0.5, 2.0)  # [rad] the response of a sensor given no range of its own: a finger's bend


class GloveSim:
    def __init__(self, sensors: int = 18, hand=None,
                 sensor_ranges: Mapping[str, Sequence[float]] | None = None,
                 wrist_toggle: bool = True, button: bool = False, light: bool = True,
                 link: str = "") -> None:
        self.names = joint_names(sensors)
        self.sensors = sensors
        self.hand = hand if hand is not None else SyntheticHand(self.names)
        ranges = dict(sensor_ranges or {})
        self.ranges: list[tuple[float, float]] = [tuple(ranges.get(n, DEFAULT_RANGE)) for n in self.names]
        for name, (lo, hi) in zip(self.names, self.ranges):
            if not hi > lo:
                raise ValueError(f"sensor range of {name}: the upper end must exceed the lower")
        self.wrist_toggle, self.button, self.light = wrist_toggle, button, light
        self.period = DEFAULT_PERIOD
        self.status_enabled = False
        self.filter = 1
        self.streaming = False
        self.fault = "none"
        self._fault_count = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._parser = serial_codec.CommandParser()
        self.counts: dict[str, int] = {"records": 0, "commands": 0, "unknown": 0}
        self._master, slave = os.openpty()
        tty.setraw(slave)
        attrs = termios.tcgetattr(slave)
        attrs[3] &= ~termios.ECHO
        termios.tcsetattr(slave, termios.TCSANOW, attrs)
        self.port = os.ttyname(slave)
        self._slave = slave  # held open so the pty survives a reader closing and reopening it
        self.link = link
        if link:
            if os.path.islink(link):
                os.unlink(link)
            os.symlink(self.port, link)
        self._start = time.monotonic()
        self._thread = threading.Thread(target=self._run, name="glove-sim", daemon=True)

    # -- control ------------------------------------------------------------------------------------------

    def start(self) -> GloveSim:
        self._thread.start()
        return self

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(2.0)
        if self.link and os.path.islink(self.link):
            os.unlink(self.link)
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)

    def inject(self, fault: str, count: int = 1) -> None:
        """Set a fault; ``sample_error`` and ``corrupt`` last ``count`` records, the others until ``none``."""
        if fault not in FAULTS:
            raise ValueError(f"unknown fault {fault!r} (faults: {', '.join(FAULTS)})")
        with self._lock:
            self.fault = fault
            self._fault_count = max(1, int(count))

    # -- the glove ----------------------------------------------------------------------------------------

    def levels(self, t: float) -> list[float]:
        """Sensor readings 0..1 of the hand at time ``t`` [s]."""
        return [(a - lo) / (hi - lo) for a, (lo, hi) in zip(self.hand.angles(t), self.ranges)]

    def _status(self) -> int | None:
        if not self.status_enabled:
            return None
        return (0x02 if self.button else 0) | (0x04 if self.light else 0)

    def _record(self, letter: bytes) -> bytes:
        t = time.monotonic() - self._start
        data = serial_codec.sensor_bytes(self.levels(t))
        status = self._status()
        with self._lock:
            fault = self.fault
            if fault in ("sample_error", "corrupt"):
                self._fault_count -= 1
                if self._fault_count <= 0:
                    self.fault = "none"
        self.counts["records"] += 1
        if fault == "unplugged":
            return serial_codec.error_record(letter, data, status, b"g")
        if fault == "sample_error":
            return serial_codec.error_record(letter, data, status, b"s")
        if fault == "corrupt":
            data = b"\x00" + data[1:]
        return serial_codec.record(letter, data, status)

    def _answer(self, command: serial_codec.Command) -> bytes:
        self.counts["commands"] += 1
        if command.kind == "read":
            return self._record(b"G")
        if command.kind == "stream":
            self.streaming = True
            return b""
        if command.kind == "stop":
            self.streaming = False
            return b""
        if command.kind == "query":
            if command.arg == b"S":
                return serial_codec.query_reply(b"S", self.sensors)
            if command.arg == b"W":
                return serial_codec.query_reply(b"W", int(self.wrist_toggle))
            if command.arg == b"T":
                return b""
        if command.kind == "filter":
            self.filter = command.arg[0]
            return b"F" + command.arg
        if command.kind == "line":
            period = serial_codec.period_from_line(command.arg)
            if period is not None:
                self.period = period
            elif command.arg.split()[:1] == [b"u"]:
                self.status_enabled = command.arg.split()[1:2] == [b"1"]
            return command.arg  # ASCII commands are echoed
        self.counts["unknown"] += 1
        return b""

    def _write(self, data: bytes) -> None:
        if data and self.fault != "silent":
            with contextlib.suppress(OSError):
                os.write(self._master, data)

    def _run(self) -> None:
        next_record = time.monotonic()
        while not self._stop.is_set():
            timeout = max(0.0, next_record - time.monotonic()) if self.streaming else 0.05
            readable, _, _ = select.select([self._master], [], [], timeout)
            if readable:
                try:
                    data = os.read(self._master, 4096)
                except OSError:
                    data = b""
                if self.fault == "silent":
                    continue
                was_streaming = self.streaming
                for command in self._parser.feed(data):
                    self._write(self._answer(command))
                if self.streaming and not was_streaming:
                    next_record = time.monotonic()
            if self.streaming and time.monotonic() >= next_record:
                self._write(self._record(b"S"))
                next_record += self.period
                if next_record < time.monotonic() - self.period:
                    next_record = time.monotonic()


HAND_SOURCES = ("synthetic", "file", "held")


def hand_from(source: str, names: Sequence[str], path: str = "",
              synthetic: Mapping[str, object] | None = None):
    """The hand the glove measures: ``synthetic``, ``file`` (CSV) or ``held`` (set at run time).

    A consumer of the glove (a virtual subject, a test) drives the ``held`` hand, or writes its angles
    to a CSV for ``file``: the emulator depends on nothing that uses it."""
    if source == "synthetic":
        return SyntheticHand(names, **dict(synthetic or {}))
    if source == "file":
        if not path:
            raise ValueError("signal source 'file' needs a CSV file path")
        return RecordedHand.from_csv(path, names)
    if source == "held":
        return HeldHand(names)
    raise ValueError(f"unknown hand source {source!r} ({', '.join(HAND_SOURCES)})")
