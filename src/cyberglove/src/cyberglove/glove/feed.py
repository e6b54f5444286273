"""The glove read loop: a thread that keeps a glove open, calibrates its records and passes them on.

Glove trouble is a state, never an exit: a missing port, a silent or unplugged glove is reported
through ``on_condition`` and retried with backoff; a sample error or a corrupted record is reported
and reading goes on.
"""

from __future__ import annotations

import threading
import time
from typing import Callable

import serial

from cyberglove.calibration import Calibration, CalibrationError, JointCalibration
from cyberglove.glove.protocol import GloveUnpluggedError, NoReplyError, ProtocolError, SampleError
from cyberglove.glove.reader import GloveInfo, GloveReader, ReaderSettings
from cyberglove.joints import joint_names
from cyberglove.sample import BAD_CALIBRATION, GLOVE_OK, NO_GLOVE, SAMPLE_ERROR, UNPLUGGED, GloveSample

SampleCallback = Callable[[GloveSample], None]
ConditionCallback = Callable[[int, str], None]


class GloveFeed:
    def __init__(self, settings: ReaderSettings, calibration: Calibration, on_sample: SampleCallback,
                 on_condition: ConditionCallback, on_open: Callable[[GloveInfo], None] | None = None,
                 retry_initial: float = 0.2, retry_max: float = 2.0,
                 holder: Callable[[str], str | None] | None = None) -> None:
        self.settings = settings
        self.holder = holder  # names the process holding a locked port (GloveReader's holder)
        self.calibration = calibration
        self.on_sample = on_sample
        self.on_condition = on_condition
        self.on_open = on_open
        self.retry_initial, self.retry_max = retry_initial, retry_max
        self.counts = {"samples": 0, "sample_errors": 0, "corrupt": 0, "reconnects": 0}
        self.names: tuple = ()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="glove-feed", daemon=True)
        self._condition = -1

    def start(self) -> None:
        self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        self._stop.set()
        self._thread.join(timeout)

    def _report(self, condition: int, text: str) -> None:
        if condition != self._condition or condition == SAMPLE_ERROR:
            self._condition = condition
            self.on_condition(condition, text)

    def _run(self) -> None:
        delay = self.retry_initial
        while not self._stop.is_set():
            reader = GloveReader(self.settings, holder=self.holder)
            try:
                info = reader.open()
                bound = self._bind(info)
                if self.on_open is not None:
                    self.on_open(info)
                delay = self.retry_initial
                self._read(reader, bound)
            except (OSError, serial.SerialException, NoReplyError) as error:
                self._report(NO_GLOVE, f"{self.settings.port}: {error}")
            except GloveUnpluggedError as error:
                self._report(UNPLUGGED, str(error))
            except ProtocolError as error:  # a reply at set-up that is no reply of a glove
                self._report(NO_GLOVE, f"{self.settings.port}: {error}")
            except CalibrationError as error:  # a glove is there: its joints are what the file lacks
                problems = "; ".join(error.problems)
                self._report(BAD_CALIBRATION, f"calibration {self.calibration.id}: {problems}")
            finally:
                reader.close()
            if self._stop.wait(delay):
                break
            self.counts["reconnects"] += 1
            delay = min(delay * 2.0, self.retry_max)

    def _bind(self, info: GloveInfo) -> JointCalibration:
        names = joint_names(info.sensors)
        bound = self.calibration.for_joints(names)
        self.names = names  # only a glove the calibration fits is described to clients
        return bound

    def _read(self, reader: GloveReader, calibration: JointCalibration) -> None:
        while not self._stop.is_set():
            try:
                record = reader.read()
            except SampleError as error:
                self.counts["sample_errors"] += 1
                self._report(SAMPLE_ERROR, str(error))
                continue
            except ProtocolError:
                self.counts["corrupt"] += 1
                continue
            arrived = time.monotonic()
            raw = record.normalized()
            angles, outside = calibration.apply(raw)
            self.counts["samples"] += 1
            if self._condition != GLOVE_OK:
                self._report(GLOVE_OK, f"reading {len(raw)} sensors at {1.0 / reader.info.period:g} Hz")
            self.on_sample(GloveSample(self.counts["samples"] - 1, arrived, raw, angles, outside,
                                       record.status))
