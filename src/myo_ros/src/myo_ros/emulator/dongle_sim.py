"""A BLED112 with one Myo in range, on a pseudo-terminal: the device path is what a client opens.

One thread serves the host: it answers every command of the Myo sequence (scan, connect, reads,
writes with procedure_completed) and, once the armband streams, sends notifications on the
armband's schedule: raw/filtered EMG as 100 notifications/s of two samples, the four EMG
characteristics in turn; preprocessed EMG and IMU at 50/s; classifier indications (arm synced after
connecting, then a pose now and then); battery level every few seconds. Notification n of a stream
leaves when its last sample exists, i.e. at session start + (n + 1) * samples / rate.

Faults: `disconnect` (the link drops: a disconnected event, the armband advertises again),
`silent` (the dongle answers nothing and sends nothing for a while), `garbage` (bytes that are no
packet, between packets), `classifier` (a pose event now, with a 3- or 6-byte payload) and
`imu_out_of_range` (the next IMU notifications carry an orientation no armband sends: every
quaternion component at its largest, a norm near 4).
"""

from __future__ import annotations

import errno
import os
import random
import select
import struct
import threading
import time
import tty

from myo_ros.emulator import bgapi_codec as codec
from myo_ros.emulator.myo_model import (
    BATTERY_LEVEL,
    CLASSIFIER_EVENT,
    EMG_DATA,
    HIDDEN_EMG,
    IMU_DATA,
    MyoModel,
    WriteRefusedError,
)
from myo_ros.emulator.signals import EMG_RATE, IMU_RATE

CONNECTION = 0
SCAN_INTERVAL = 0.1  # [s] between advertisements while the host scans
CONNECTED_FLAGS = 0x05  # connected | completed
POSES = [1, 2, 3, 4, 5, 0]
FAULTS = ("disconnect", "silent", "garbage", "garbage_rate", "classifier", "imu_out_of_range")
IMPOSSIBLE_QUATERNION = [32767] * 4  # w, x, y, z as sent (/16384): a norm of 4, not 1


class DongleSim:
    def __init__(self, source, address: str = "FA:3A:9A:16:C4:12", model: MyoModel | None = None,
                 rssi: int = -57, classifier_bytes: int = 6, pose_period: float = 2.0,
                 battery_period: float = 5.0, sync_delay: float = 0.5, other_devices: int = 1,
                 clock=time.time) -> None:
        if classifier_bytes not in (3, 6):
            raise ValueError("classifier payloads have 3 or 6 bytes")
        self.source = source
        self.address = bytes(int(p, 16) for p in reversed(address.split(":")))
        self.model = model or MyoModel()
        self.rssi = rssi
        self.classifier_bytes = classifier_bytes
        self.pose_period = pose_period
        self.battery_period = battery_period
        self.sync_delay = sync_delay
        self.other_devices = other_devices
        self.clock = clock
        self.reader = codec.CommandReader()
        self._master, slave = os.openpty()
        tty.setraw(slave)
        self.device = os.ttyname(slave)
        os.close(slave)  # the client opens it; EIO on the master means nobody has it open
        os.set_blocking(self._master, False)
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="myo_sim", daemon=True)
        self.scanning = False
        self.connected = False
        self.silent_until = 0.0
        self._garbage_rate = 0.0
        self._impossible_imu = 0  # IMU notifications still to send with an impossible orientation
        self._rng = random.Random(7)
        # Streaming state of the current connection.
        self.session_start: float | None = None  # time of this connection's first EMG and IMU sample
        self.session_first_emg = self.session_first_imu = 0  # their indices
        self.emg_index = 0  # next EMG sample (raw/filtered) or envelope sample (preprocessed)
        self.imu_index = 0
        self._next_scan = 0.0
        self._emg_sent = self._imu_sent = 0
        self._next_pose = self._next_battery = 0.0
        self._synced = False
        self._pose = 0
        self.sent = {"emg": 0, "imu": 0, "classifier": 0, "battery": 0}
        self.dropped_writes = 0
        self.commands = 0

    # --- control -------------------------------------------------------------------------------

    def start(self) -> DongleSim:
        self._thread.start()
        return self

    def stop(self) -> None:
        if self._stop.is_set():
            return
        self._stop.set()
        self._thread.join(timeout=2.0)
        os.close(self._master)

    def __enter__(self) -> DongleSim:
        return self.start()

    def __exit__(self, *_) -> None:
        self.stop()

    def inject(self, fault: str, value: float = 0.0) -> str:
        """Apply a fault now; returns what was done."""
        with self._lock:
            if fault == "disconnect":
                if not self.connected:
                    return "not connected"
                self._drop(codec.SUPERVISION_TIMEOUT)
                return "link dropped"
            if fault == "silent":
                self.silent_until = self.clock() + (value or 3.0)
                return f"silent for {value or 3.0:g} s"
            if fault == "garbage":
                self._send(bytes(self._rng.randrange(256) for _ in range(int(value) or 16)))
                return "garbage sent"
            if fault == "garbage_rate":
                self._garbage_rate = value
                return f"garbage after {value:g} of packets"
            if fault == "imu_out_of_range":
                self._impossible_imu = int(value) or 1
                return f"the next {self._impossible_imu} IMU notifications with a quaternion of norm 4"
            if fault == "classifier":
                if not (self.connected and self.model.classifier_streaming()):
                    return "classifier not enabled"
                self._classifier(bytes([3, int(value) if value else 1, 1]), force_bytes=True)
                return "pose event sent"
        raise ValueError(f"fault must be one of {', '.join(FAULTS)}, got {fault!r}")

    # --- the loop ----------------------------------------------------------------------------

    def _run(self) -> None:
        while not self._stop.is_set():
            timeout = self._due_in()
            try:
                ready, _, _ = select.select([self._master], [], [], timeout)
            except (OSError, ValueError):
                return
            if ready:
                try:
                    data = os.read(self._master, 4096)
                except BlockingIOError:
                    data = b""
                except OSError as error:
                    if error.errno != errno.EIO:
                        raise
                    self._host_gone()
                    self._stop.wait(0.05)
                    continue
                if data and self.clock() >= self.silent_until:
                    for command in self.reader.feed(data):
                        self._handle(command)
            self._tick()

    def _host_gone(self) -> None:
        """Nobody has the device open: the host went away without disconnecting."""
        with self._lock:
            if self.connected:
                self.connected = False
                self.session_start = None
            self.scanning = False
            self.reader = codec.CommandReader()

    def _due_in(self) -> float:
        now = self.clock()
        due = [0.05]
        if self.scanning:
            due.append(self._next_scan - now)
        start = self.session_start
        if self.connected and start is not None:
            due.append(start + (self._emg_sent + 1) * self._emg_period() - now)
            due.append(start + (self._imu_sent + 1) / IMU_RATE - now)
        return max(0.0, min(due))

    def _emg_period(self) -> float:
        if self.model.raw_emg_streaming():
            return 2 / EMG_RATE
        return 1 / 50.0

    def _send(self, data: bytes) -> None:
        try:
            os.write(self._master, data)
        except BlockingIOError:
            self.dropped_writes += 1  # the host does not read: the dongle's buffer overflows
        except OSError as error:
            if error.errno != errno.EIO:
                raise
            self.dropped_writes += 1

    # --- commands ------------------------------------------------------------------------------

    def _handle(self, command: codec.HostCommand) -> None:
        self.commands += 1
        key, body = (command.cls, command.cmd), command.payload
        with self._lock:
            if key == (6, 4):  # gap_end_procedure
                running = self.scanning
                self.scanning = False
                self._send(codec.result_response(6, 4, codec.SUCCESS if running else codec.WRONG_STATE))
            elif key == (3, 0) and len(body) == 1:  # connection_disconnect
                if self.connected and body[0] == CONNECTION:
                    self._send(codec.connection_result_response(3, 0, body[0], codec.SUCCESS))
                    self._drop(codec.LOCAL_HOST_TERMINATED)
                else:
                    self._send(codec.connection_result_response(3, 0, body[0], codec.NOT_CONNECTED))
            elif key == (6, 2) and len(body) == 1:  # gap_discover
                self.scanning = not self.connected
                self._next_scan = self.clock()
                self._send(codec.result_response(6, 2, codec.SUCCESS))
            elif key == (6, 3) and len(body) == 15:  # gap_connect_direct
                self._connect(body)
            elif key == (4, 4) and len(body) == 3:  # attclient_read_by_handle
                self._read(*struct.unpack("<BH", body))
            elif key == (4, 5) and len(body) >= 4:  # attclient_attribute_write
                connection, handle, length = struct.unpack_from("<BHB", body)
                self._write(connection, handle, body[4:4 + length])
            else:
                self._send(codec.result_response(command.cls, command.cmd, codec.UNKNOWN_COMMAND))

    def _connect(self, body: bytes) -> None:
        address = body[:6]
        _, interval_max, timeout, latency = struct.unpack_from("<HHHH", body, 7)
        if self.connected:
            self._send(codec.connect_direct_response(codec.WRONG_STATE, CONNECTION))
            return
        self.scanning = False
        self._send(codec.connect_direct_response(codec.SUCCESS, CONNECTION))
        if address != self.address:
            return  # nobody there: the real dongle keeps trying until end_procedure
        self.connected = True
        self.model.reset_connection()
        self.session_start = None
        self._synced = False
        self._send(codec.connection_status_event(CONNECTION, CONNECTED_FLAGS, address, interval_max,
                                                 timeout, latency))

    def _read(self, connection: int, handle: int) -> None:
        if not self.connected or connection != CONNECTION:
            self._send(codec.connection_result_response(4, 4, connection, codec.NOT_CONNECTED))
            return
        self._send(codec.connection_result_response(4, 4, connection, codec.SUCCESS))
        value = self.model.read(handle)
        if value is None:
            self._send(codec.procedure_completed_event(connection, codec.INVALID_HANDLE, handle))
        else:
            self._send(codec.attribute_value_event(connection, handle, codec.ATTRIBUTE_READ, value))

    def _write(self, connection: int, handle: int, value: bytes) -> None:
        if not self.connected or connection != CONNECTION:
            self._send(codec.connection_result_response(4, 5, connection, codec.NOT_CONNECTED))
            return
        self._send(codec.connection_result_response(4, 5, connection, codec.SUCCESS))
        was_streaming = self._streaming()
        try:
            self.model.write(handle, value)
            result = codec.SUCCESS
        except WriteRefusedError as refused:
            result = refused.args[0]
        self._send(codec.procedure_completed_event(connection, result, handle))
        if self._streaming() and not was_streaming:
            self._begin_streaming()

    def _streaming(self) -> bool:
        m = self.model
        return m.raw_emg_streaming() or m.hidden_emg_streaming() or m.imu_streaming()

    def _begin_streaming(self) -> None:
        now = self.clock()
        self.session_start = now
        self.session_first_emg, self.session_first_imu = self.emg_index, self.imu_index
        self._emg_sent = self._imu_sent = 0
        self._next_pose = now + self.sync_delay
        self._next_battery = now + self.battery_period

    def _drop(self, reason: int) -> None:
        self.connected = False
        self.session_start = None
        self.model.reset_connection()
        self._send(codec.disconnected_event(CONNECTION, reason))

    # --- what the armband sends ------------------------------------------------------------------

    def _tick(self) -> None:
        with self._lock:
            now = self.clock()
            if now < self.silent_until:
                self._skip_to(now)
                return
            if self.scanning and now >= self._next_scan:
                self._advertise()
                self._next_scan = now + SCAN_INTERVAL
            if not self.connected or self.session_start is None:
                return
            self._stream(now)

    def _skip_to(self, now: float) -> None:
        """While silent, the armband's data is lost, not delayed."""
        start = self.session_start
        if not self.connected or start is None:
            return
        while start + (self._emg_sent + 1) * self._emg_period() <= now:
            self._emg_sent += 1
            self.emg_index += 2 if self.model.raw_emg_streaming() else 1
        while start + (self._imu_sent + 1) / IMU_RATE <= now:
            self._imu_sent += 1
            self.imu_index += 1

    def _advertise(self) -> None:
        for n in range(self.other_devices):
            # Another BLE device in range, with no Myo service: the client must pass it over.
            other = bytes([0x10 + n, 0x22, 0x33, 0x44, 0x55, 0x66])
            self._send(codec.scan_response_event(-70, other, b"\x02\x01\x06\x05\x09Tag" + bytes([n])))
        self._send(codec.scan_response_event(self.rssi, self.address, self.model.advertising_data()))

    def _stream(self, now: float) -> None:
        m = self.model
        start = self.session_start
        period = self._emg_period()
        while start + (self._emg_sent + 1) * period <= now:
            if m.raw_emg_streaming():
                handle = EMG_DATA[self._emg_sent % 4]
                samples = [self.source.emg(self.emg_index), self.source.emg(self.emg_index + 1)]
                self.emg_index += 2
                self._notify(handle, struct.pack("<16b", *samples[0], *samples[1]))
            elif m.hidden_emg_streaming():
                pods = self.source.envelope(self.emg_index)
                self.emg_index += 1
                self._notify(HIDDEN_EMG, struct.pack("<8HB", *pods, 0))
            self._emg_sent += 1
            self.sent["emg"] += 1
        while start + (self._imu_sent + 1) / IMU_RATE <= now:
            if m.imu_streaming():
                values = self.source.imu(self.imu_index)
                if self._impossible_imu > 0:
                    self._impossible_imu -= 1
                    values = IMPOSSIBLE_QUATERNION + list(values[4:])
                self._notify(IMU_DATA, struct.pack("<10h", *values))
                self.sent["imu"] += 1
            self.imu_index += 1
            self._imu_sent += 1
        if m.classifier_streaming() and now >= self._next_pose:
            if not self._synced:
                self._classifier(bytes([1, 1, 1]))  # arm synced: right arm, x toward the wrist
                self._synced = True
            else:
                self._classifier(bytes([3, POSES[self._pose % len(POSES)], 0]))
                self._pose += 1
            self._next_pose = now + self.pose_period
        if m.subscribed(BATTERY_LEVEL) and now >= self._next_battery:
            self._notify(BATTERY_LEVEL, bytes([m.battery]))
            self.sent["battery"] += 1
            self._next_battery = now + self.battery_period

    def _classifier(self, head: bytes, force_bytes: bool = False) -> None:
        payload = head + b"\x00\x00\x00" if (self.classifier_bytes == 6 or force_bytes) else head
        self._send(codec.attribute_value_event(CONNECTION, CLASSIFIER_EVENT, codec.ATTRIBUTE_INDICATE,
                                               payload))
        self.sent["classifier"] += 1

    def _notify(self, handle: int, value: bytes) -> None:
        self._send(codec.attribute_value_event(CONNECTION, handle, codec.ATTRIBUTE_NOTIFY, value))
        if self._garbage_rate and self._rng.random() < self._garbage_rate:
            self._send(bytes(self._rng.randrange(256) for _ in range(5)))
