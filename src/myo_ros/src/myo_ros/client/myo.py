"""One Myo armband behind a BLED112: the connection sequence, the armband's commands, its data.

The sequence is myo-raw's, handle by handle (reference: sensor-protocols.md A.2/A.3), with what the
public drivers lack: every step has a deadline, the armband is found by its service UUID or a given
address, 3- and 6-byte classifier payloads both decode, every EMG mode is selectable, and the
armband is told never to sleep (otherwise it disconnects after ~30 s lying still).
"""

from __future__ import annotations

import contextlib
import struct
import threading
from dataclasses import dataclass
from typing import Callable, Protocol

from myo_ros.client import bgapi, myohw
from myo_ros.client.bgapi import Packet
from myo_ros.client.dongle import Dongle, DongleError


@dataclass
class Timeouts:
    command: float = 1.0  # [s] a response from the dongle
    scan: float = 10.0  # [s] an advertisement of a Myo
    connect: float = 5.0  # [s] connection status after connect_direct
    attribute: float = 2.0  # [s] an attribute value or a write's procedure_completed


class Listener(Protocol):
    def on_emg(self, samples: list, moving: int, handle: int, arrival: float) -> None: ...
    def on_imu(self, sample: myohw.ImuSample, arrival: float) -> None: ...
    def on_classifier(self, event: myohw.ClassifierEvent, arrival: float) -> None: ...
    def on_battery(self, level: int, arrival: float) -> None: ...
    def on_disconnected(self, reason: int) -> None: ...
    def on_bad_value(self, handle: int, error: str) -> None: ...


def parse_address(text: str) -> bytes:
    """'FA:3A:9A:16:C4:12' -> the 6 bytes as BGAPI sends them (least significant first)."""
    parts = text.replace("-", ":").split(":")
    if len(parts) != 6 or not all(len(p) == 2 for p in parts):
        raise ValueError(f"a Bluetooth address looks like FA:3A:9A:16:C4:12, got {text!r}")
    try:
        return bytes(int(p, 16) for p in reversed(parts))
    except ValueError:
        raise ValueError(f"a Bluetooth address looks like FA:3A:9A:16:C4:12, got {text!r}") from None


def is_myo(scan: bgapi.ScanResponse) -> bool:
    return myohw.SERVICE_UUID in bgapi.advertised_uuids(scan.data)


@dataclass
class Connection:
    handle: int
    address: str
    rssi: int | None
    firmware: myohw.Firmware
    name: str
    emg_mode: str


class MyoLink:
    """Drives one armband through a Dongle whose events it decodes (set as the dongle's on_event)."""

    def __init__(self, dongle: Dongle, listener: Listener, timeouts: Timeouts | None = None,
                 log: Callable[[str], None] = lambda _: None) -> None:
        self.dongle = dongle
        self.listener = listener
        self.timeouts = timeouts or Timeouts()
        self.log = log
        self.connection: Connection | None = None
        self._conn = -1
        self._lock = threading.Lock()  # one procedure at a time: the node's vibrate vs. the sequence
        self.unknown_notifications = 0
        dongle.on_event = self.handle_event

    # --- the sequence ----------------------------------------------------------------------------

    def connect(self, emg_mode: str, address: str = "") -> Connection:
        if emg_mode not in myohw.EMG_RATE:
            raise ValueError(f"EMG mode must be one of {sorted(myohw.EMG_RATE)}, got {emg_mode!r}")
        with self._lock:
            t = self.timeouts
            # A previous run may have left a scan or connections open on the dongle.
            self.dongle.command(bgapi.gap_end_procedure(), t.command, check=False)
            for connection in (0, 1, 2):
                self.dongle.command(bgapi.connection_disconnect(connection), t.command, check=False)
            if address:
                target, rssi = parse_address(address), None
            else:
                target, rssi = self._discover()
            status_wait = self.dongle.expect(bgapi.CONNECTION_STATUS)
            response = self.dongle.command(bgapi.gap_connect_direct(target), t.command)
            self._conn = response.payload[-1]
            status = bgapi.connection_status(self.dongle.wait(status_wait, t.connect, "connection status"))
            if not status.connected:
                raise DongleError(f"the dongle reports the connection to {_text(target)} as not connected")
            firmware = myohw.firmware(self._read(myohw.FIRMWARE))
            name = ""
            if firmware.legacy:
                if emg_mode != "preprocessed":
                    self.log(f"firmware {firmware} streams only preprocessed EMG; {emg_mode} is unavailable")
                    emg_mode = "preprocessed"
                self._start_legacy()
            else:
                name = self._read(myohw.DEVICE_NAME).rstrip(b"\x00").decode("utf-8", "replace")
                self._start(emg_mode)
            self.connection = Connection(self._conn, _text(target), rssi, firmware, name, emg_mode)
            return self.connection

    def _discover(self) -> tuple[bytes, int]:
        t = self.timeouts
        found = self.dongle.expect(bgapi.GAP_SCAN_RESPONSE, lambda p: is_myo(bgapi.scan_response(p)))
        self.dongle.command(bgapi.gap_discover(), t.command)
        try:
            scan = bgapi.scan_response(self.dongle.wait(found, t.scan, "Myo advertisement"))
        finally:
            self.dongle.command(bgapi.gap_end_procedure(), t.command, check=False)
        return scan.sender, scan.rssi

    def _start(self, emg_mode: str) -> None:
        self._write(myohw.IMU_CCCD, myohw.NOTIFY)
        self._write(myohw.CLASSIFIER_CCCD, myohw.INDICATE)
        if emg_mode == "preprocessed":
            self._write(myohw.PREPROCESSED_EMG_CCCD, myohw.NOTIFY)
        else:
            for cccd in myohw.RAW_EMG_CCCD:
                self._write(cccd, myohw.NOTIFY)
        self._write(myohw.COMMAND, myohw.set_mode(emg_mode))
        self._write(myohw.COMMAND, myohw.never_sleep())
        self._write(myohw.BATTERY_CCCD, myohw.NOTIFY)
        self.listener.on_battery(myohw.battery(self._read(myohw.BATTERY)), self.dongle.clock())

    def _start_legacy(self) -> None:
        self._write(myohw.COMMAND, b"\x01\x02\x00\x00")
        self._write(myohw.PREPROCESSED_EMG_CCCD, myohw.NOTIFY)
        self._write(myohw.IMU_CCCD, myohw.NOTIFY)
        self._write(myohw.COMMAND, myohw.legacy_stream_parameters())

    def _read(self, handle: int) -> bytes:
        value = self.dongle.expect(bgapi.ATTCLIENT_ATTRIBUTE_VALUE,
                                   lambda p: bgapi.attribute_value(p).handle == handle)
        self.dongle.command(bgapi.read_by_handle(self._conn, handle), self.timeouts.command)
        return bgapi.attribute_value(self.dongle.wait(value, self.timeouts.attribute,
                                                      f"value of handle 0x{handle:02x}")).value

    def _write(self, handle: int, value: bytes) -> None:
        done = self.dongle.expect(bgapi.ATTCLIENT_PROCEDURE_COMPLETED)
        self.dongle.command(bgapi.attribute_write(self._conn, handle, value), self.timeouts.command)
        packet = self.dongle.wait(done, self.timeouts.attribute, f"completion of the write to 0x{handle:02x}")
        _, result, _ = bgapi.procedure_completed(packet)
        if result:
            raise DongleError(f"the armband refused the write to 0x{handle:02x} (result 0x{result:04x})")

    # --- commands while streaming ------------------------------------------------------------------

    def vibrate(self, length: int) -> None:
        self._command(myohw.vibrate(length))

    def set_leds(self, logo: tuple, line: tuple) -> None:
        self._command(myohw.set_leds(logo, line))

    def _command(self, value: bytes) -> None:
        if self.connection is None:
            raise DongleError("no armband connected")
        with self._lock:
            self._write(myohw.COMMAND, value)

    def disconnect(self) -> None:
        """Tell the dongle to drop the link (best effort: the dongle may already be gone)."""
        if self.connection is None or not self.dongle.alive:
            return
        with self._lock, contextlib.suppress(DongleError):
            self.dongle.command(bgapi.connection_disconnect(self._conn), self.timeouts.command, check=False)
        self.connection = None

    # --- events (reader thread) ----------------------------------------------------------------

    def handle_event(self, packet: Packet, arrival: float) -> None:
        if packet.key == bgapi.CONNECTION_DISCONNECTED:
            connection, reason = bgapi.disconnected_reason(packet)
            if connection == self._conn and self.connection is not None:
                self.listener.on_disconnected(reason)
            return
        if packet.key != bgapi.ATTCLIENT_ATTRIBUTE_VALUE or self.connection is None:
            return
        value = bgapi.attribute_value(packet)
        handle = value.handle
        try:
            if handle in myohw.RAW_EMG:
                first, second = myohw.raw_emg(value.value)
                self.listener.on_emg([first, second], 0, handle, arrival)
            elif handle == myohw.IMU:
                self.listener.on_imu(myohw.imu(value.value), arrival)
            elif handle == myohw.PREPROCESSED_EMG:
                pods, moving = myohw.preprocessed_emg(value.value)
                self.listener.on_emg([pods], moving, handle, arrival)
            elif handle == myohw.CLASSIFIER:
                self.listener.on_classifier(myohw.classifier(value.value), arrival)
            elif handle == myohw.BATTERY:
                self.listener.on_battery(myohw.battery(value.value), arrival)
            else:
                self.unknown_notifications += 1
        except (ValueError, struct.error) as error:
            self.listener.on_bad_value(handle, str(error))


def _text(address: bytes) -> str:
    return ":".join(f"{b:02X}" for b in reversed(address))
