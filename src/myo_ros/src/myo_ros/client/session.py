"""Keeps one armband streaming: connect, watch, reconnect; stamps every sample; says how it is going.

A session is one thread that connects (opening the port, the Myo sequence), then watches for the
end of the connection: the dongle's disconnected event, the port failing, or no data for
`stall_timeout` (a silent dongle, the armband out of range). It then reconnects with a growing
back-off until stopped. Samples are stamped by StreamCounter and handed to the sink with their
global index, so a consumer sees a gap exactly where data was lost.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Protocol

from bento_common.diagnostics import ERROR, OK, WARN, Status
from bento_common.ports.serial_lock import PortInUseError
from myo_ros.client import myohw
from myo_ros.client.dongle import Dongle, DongleError, DongleTimeoutError
from myo_ros.client.myo import Connection, MyoLink, Timeouts
from myo_ros.client.stream_counter import StreamCounter

RATE_WINDOW = 0.5  # [s] shortest interval a diagnostics rate is measured over


@dataclass
class SessionConfig:
    port: str = ""  # empty: find a BLED112 (USB 2458:0001)
    mac: str = ""  # empty: connect to the first Myo that advertises
    emg_mode: str = "raw"
    timeouts: Timeouts = field(default_factory=Timeouts)
    stall_timeout: float = 1.0  # [s] without any notification: the link is dead
    backoff_initial: float = 0.5  # [s]
    backoff_max: float = 5.0  # [s]
    gap_threshold: float = 0.25  # [s] later than the sample clock predicts: data was lost
    clock_window: float = 5.0  # [s]
    max_slew: float = 0.0005  # [s/s]
    catch_up_slew: float = 0.02  # [s/s]
    min_rate_fraction: float = 0.9  # below this fraction of the nominal rate: a warning
    low_battery: int = 10  # [%]
    quaternion_tolerance: float = 0.1  # |norm - 1| beyond this: an IMU sample no armband sends


class Sink(Protocol):
    def emg(self, first_index: int, samples: list, stamps: list, moving: int) -> None: ...
    def imu(self, index: int, sample: myohw.ImuSample, stamp: float) -> None: ...
    def classifier(self, event: myohw.ClassifierEvent, stamp: float) -> None: ...
    def state(self, state: str, detail: str) -> None: ...


class MyoSession:
    def __init__(self, config: SessionConfig, sink: Sink, port_source: Callable[[], str] | None = None,
                 clock: Callable[[], float] = time.time) -> None:
        self.config = config
        self.sink = sink
        self.port_source = port_source or (lambda: config.port)
        self.clock = clock
        rate = myohw.EMG_RATE[config.emg_mode]
        self.emg = self._counter(rate, 2)
        self.imu_counter = self._counter(myohw.IMU_RATE, 1)
        self.connection: Connection | None = None
        self.link: MyoLink | None = None
        self.state = "starting"
        self.last_error = ""
        self.connects = 0
        self.battery: int | None = None
        self.bad_values = 0
        self.imu_out_of_range = 0
        self.imu_out_of_range_reported = 0
        self.last_bad_quaternion_norm = 1.0
        self.emg_lost_reported = 0
        self._port = ""
        self._dongle: Dongle | None = None
        self._last_data = 0.0
        self._ended = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="myo session", daemon=True)
        self._rates_at: tuple | None = None
        self._rates: tuple = (None, None)
        self._status_lock = threading.Lock()

    def _counter(self, rate: float, per_packet: int) -> StreamCounter:
        c = self.config
        return StreamCounter(rate, per_packet, c.gap_threshold, c.clock_window, c.max_slew, c.catch_up_slew)

    # --- control -------------------------------------------------------------------------------

    def start(self) -> None:
        self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        self._stop.set()
        self._ended.set()
        self._thread.join(timeout)

    def vibrate(self, length: int) -> None:
        link = self.link
        if link is None or self.state != "streaming":
            raise DongleError("no armband connected")
        link.vibrate(length)

    # --- the thread ------------------------------------------------------------------------------

    def _set_state(self, state: str, detail: str = "") -> None:
        self.state = state
        if state in ("error", "disconnected"):
            self.last_error = detail
        self.sink.state(state, detail)

    def _run(self) -> None:
        backoff = self.config.backoff_initial
        while not self._stop.is_set():
            try:
                self._connect()
                backoff = self.config.backoff_initial
                self._watch()
            except DongleTimeoutError as error:
                self._set_state("error", f"the dongle on {self._port} does not answer: {error}")
            except (DongleError, PortInUseError, ValueError) as error:
                self._set_state("error", str(error))
            finally:
                self._close()
            if self._stop.wait(backoff):
                break
            backoff = min(backoff * 2, self.config.backoff_max)
        self._set_state("stopped")

    def _connect(self) -> None:
        self._set_state("connecting")
        self._port = self.port_source()
        if not self._port:
            raise DongleError("no BLED112 dongle found (USB 2458:0001); give the port")
        self._ended.clear()
        dongle = Dongle(self._port, clock=self.clock)
        self._dongle = dongle
        self.link = MyoLink(dongle, self, self.config.timeouts)
        dongle.open()
        connection = self.link.connect(self.config.emg_mode, self.config.mac)
        self.connection = connection
        raw = connection.emg_mode != "preprocessed"
        self.emg.new_session(myohw.EMG_RATE[connection.emg_mode], 2 if raw else 1,
                             myohw.RAW_EMG if raw else None)
        self.imu_counter.new_session()
        self.connects += 1
        self._last_data = time.monotonic()
        self._set_state("streaming", f"{connection.name or 'Myo'} {connection.address} on {self._port}, "
                                     f"firmware {connection.firmware}, {connection.emg_mode} EMG")

    def _watch(self) -> None:
        stall = self.config.stall_timeout
        while not self._stop.is_set():
            self._ended.wait(min(0.1, stall))
            if self._stop.is_set():
                return
            dongle = self._dongle
            if dongle is not None and dongle.failure is not None:
                self._set_state("disconnected", f"{self._port}: {dongle.failure}")
                return
            if self._ended.is_set():
                self._set_state("disconnected", "the armband dropped the connection")
                return
            if time.monotonic() - self._last_data > stall:
                self._set_state("disconnected", f"no data from the armband for {stall:g} s")
                return

    def _close(self) -> None:
        if self.link is not None:
            self.link.disconnect()
        if self._dongle is not None:
            self._dongle.close()
        self.connection = None
        self._dongle = None

    # --- events from the link (reader thread) ------------------------------------------------

    def on_emg(self, samples: list, moving: int, handle: int, arrival: float) -> None:
        self._last_data = time.monotonic()
        first, _ = self.emg.push(len(samples), arrival, handle)
        stamps = [self.emg.stamp(first + i) for i in range(len(samples))]
        self.sink.emg(first, samples, stamps, moving)

    def on_imu(self, sample: myohw.ImuSample, arrival: float) -> None:
        self._last_data = time.monotonic()
        index, _ = self.imu_counter.push(1, arrival)
        if abs(sample.quaternion_norm - 1.0) > self.config.quaternion_tolerance:
            # Rejected like a malformed value, counted apart: its index stays used, so a consumer
            # sees the gap.
            self.imu_out_of_range += 1
            self.last_bad_quaternion_norm = sample.quaternion_norm
            return
        self.sink.imu(index, sample, self.imu_counter.stamp(index))

    def on_classifier(self, event: myohw.ClassifierEvent, arrival: float) -> None:
        self._last_data = time.monotonic()
        self.sink.classifier(event, arrival)

    def on_battery(self, level: int, arrival: float) -> None:
        self.battery = level

    def on_disconnected(self, reason: int) -> None:
        self._ended.set()

    def on_bad_value(self, handle: int, error: str) -> None:
        self.bad_values += 1

    # --- diagnostics -----------------------------------------------------------------------------

    def statuses(self, name: str, now: float | None = None) -> list[Status]:
        """One Status for the armband; rates are measured since the previous call."""
        now = time.monotonic() if now is None else now
        with self._status_lock:
            counts = (now, self.emg.received, self.imu_counter.received)
            if self._rates_at is None:
                self._rates_at = counts
            elif now - self._rates_at[0] >= RATE_WINDOW:
                # Callers may come close together (a state change and the timer): a rate is only
                # measured over at least RATE_WINDOW, otherwise the previous one stands.
                dt = now - self._rates_at[0]
                self._rates = ((counts[1] - self._rates_at[1]) / dt, (counts[2] - self._rates_at[2]) / dt)
                self._rates_at = counts
            emg_rate, imu_rate = self._rates
        c = self.connection
        status = Status(name, hardware_id=(c.address if c else self.config.mac) or self._port or "BLED112")
        status.add("state", self.state).add("port", self._port or "-")
        status.add("EMG mode", c.emg_mode if c else self.config.emg_mode)
        framer = self._dongle.framer if self._dongle is not None else None
        if c is not None:
            status.add("firmware", str(c.firmware)).add("RSSI [dBm]", "-" if c.rssi is None else c.rssi)
        status.add("battery [%]", "-" if self.battery is None else self.battery)
        if emg_rate is not None:
            status.add("EMG rate [Hz]", emg_rate).add("IMU rate [Hz]", imu_rate)
        status.add("EMG samples", self.emg.received).add("IMU samples", self.imu_counter.received)
        status.add("lost EMG samples", self.emg.lost).add("lost IMU samples", self.imu_counter.lost)
        status.add("malformed values", self.bad_values).add("connections", self.connects)
        status.add("IMU samples out of range", self.imu_out_of_range)
        if framer is not None:
            status.add("skipped bytes", framer.skipped_bytes)
        if self.state != "streaming":
            with self._status_lock:  # a rate spanning an outage says nothing about the new link
                self._rates, self._rates_at = (None, None), None
            return [status.set(ERROR, f"{self.state}: {self.last_error}" if self.last_error else self.state)]
        status.set(OK, "streaming")
        nominal = myohw.EMG_RATE[c.emg_mode] if c else 0.0
        if emg_rate is not None and emg_rate < self.config.min_rate_fraction * nominal:
            status.escalate(WARN, f"EMG at {emg_rate:.0f} Hz, expected {nominal:.0f} Hz")
        if emg_rate is not None and imu_rate < self.config.min_rate_fraction * myohw.IMU_RATE:
            status.escalate(WARN, f"IMU at {imu_rate:.0f} Hz, expected {myohw.IMU_RATE:.0f} Hz")
        if self.emg.lost > self.emg_lost_reported:
            status.escalate(WARN, f"{self.emg.lost - self.emg_lost_reported} EMG samples lost")
            self.emg_lost_reported = self.emg.lost
        if self.imu_out_of_range > self.imu_out_of_range_reported:
            new = self.imu_out_of_range - self.imu_out_of_range_reported
            status.escalate(WARN, f"{new} IMU samples out of range rejected (orientation quaternion "
                                  f"of norm {self.last_bad_quaternion_norm:.3g}, not 1)")
            self.imu_out_of_range_reported = self.imu_out_of_range
        if self.battery is not None and self.battery < self.config.low_battery:
            status.escalate(WARN, f"battery at {self.battery} %")
        return [status]
