"""The armband's attribute table and what writes to it do (myohw.h, and what myo-raw/pyomyo write).

Reading gives the stored value; writing a client characteristic configuration (CCCD) switches a
characteristic's notifications (01 00) or indications (02 00); writing the command characteristic
sets the streaming mode, vibrates, sets the LEDs, the sleep mode, or puts the armband to sleep.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

# The control service UUID d5060001-a904-deb9-4748-2c7f4a124842, least significant byte first.
MYO_UUID = bytes([0x42, 0x48, 0x12, 0x4A, 0x7F, 0x2C, 0x48, 0x47,
                  0xB9, 0xDE, 0x04, 0xA9, 0x01, 0x00, 0x06, 0xD5])

# Value handles and their CCCDs.
NAME, BATTERY_LEVEL, FIRMWARE_VERSION, COMMAND_CHAR = 0x03, 0x11, 0x17, 0x19
IMU_DATA, CLASSIFIER_EVENT, HIDDEN_EMG = 0x1C, 0x23, 0x27
EMG_DATA = [0x2B, 0x2E, 0x31, 0x34]
CCCD_OF = {0x12: BATTERY_LEVEL, 0x1D: IMU_DATA, 0x24: CLASSIFIER_EVENT, 0x28: HIDDEN_EMG,
           0x2C: 0x2B, 0x2F: 0x2E, 0x32: 0x31, 0x35: 0x34}

# Command characteristic opcodes (myohw_command_t).
SET_MODE, LEGACY_PARAMETERS, VIBRATE, DEEP_SLEEP, SET_LEDS, SLEEP_MODE = 0x01, 0x02, 0x03, 0x04, 0x06, 0x09
EMG_MODE_NAMES = {0: "none", 1: "preprocessed", 2: "filtered", 3: "raw"}


class WriteRefusedError(Exception):
    """The write is not valid for this handle; the value is the ATT error code."""


@dataclass
class MyoModel:
    name: str = "Myo"
    firmware: tuple = (1, 5, 1970, 2)
    battery: int = 87
    emg_mode: int = 0
    imu_mode: int = 0
    classifier_mode: int = 0
    legacy_streaming: bool = False
    sleep_mode: int = 0  # 0: sleep when still (after ~30 s), 1: never sleep
    asleep: bool = False
    subscriptions: dict = field(default_factory=dict)  # value handle -> 1 notify / 2 indicate
    vibrations: list = field(default_factory=list)
    leds: tuple = ()
    writes: list = field(default_factory=list)  # (handle, value) in order, for tests

    def reset_connection(self) -> None:
        """What a new connection starts from: nothing subscribed, no streaming."""
        self.subscriptions.clear()
        self.emg_mode = self.imu_mode = self.classifier_mode = 0
        self.legacy_streaming = False
        self.asleep = False

    @property
    def legacy(self) -> bool:
        return self.firmware[0] == 0

    def read(self, handle: int) -> bytes | None:
        if handle == NAME:
            return self.name.encode()
        if handle == FIRMWARE_VERSION:
            return struct.pack("<4H", *self.firmware)
        if handle == BATTERY_LEVEL:
            return bytes([self.battery])
        if handle in CCCD_OF:
            return struct.pack("<H", self.subscriptions.get(CCCD_OF[handle], 0))
        return None

    def write(self, handle: int, value: bytes) -> None:
        self.writes.append((handle, bytes(value)))
        if handle in CCCD_OF:
            if len(value) != 2:
                raise WriteRefusedError(0x040D)  # invalid attribute value length
            # pyomyo writes 01 10 to the battery CCCD; only the low bits mean anything.
            self.subscriptions[CCCD_OF[handle]] = value[0] & 0x03
            return
        if handle != COMMAND_CHAR:
            raise WriteRefusedError(0x0403)  # write not permitted
        if len(value) < 2 or len(value) != 2 + value[1]:
            raise WriteRefusedError(0x040D)
        self._command(value[0], value[2:])

    def _command(self, opcode: int, body: bytes) -> None:
        if opcode == SET_MODE and len(body) == 3:
            if body[0] not in EMG_MODE_NAMES:
                raise WriteRefusedError(0x0480)
            self.emg_mode, self.imu_mode, self.classifier_mode = body
        elif opcode == LEGACY_PARAMETERS and self.legacy:
            self.legacy_streaming = True
        elif opcode == VIBRATE and len(body) == 1 and body[0] in (0, 1, 2, 3):
            self.vibrations.append(body[0])
        elif opcode == SET_LEDS and len(body) == 6:
            self.leds = tuple(body)
        elif opcode == SLEEP_MODE and len(body) == 1:
            self.sleep_mode = body[0]
        elif opcode == DEEP_SLEEP and not body:
            self.asleep = True
        elif opcode == SET_MODE and self.legacy and len(body) == 2:
            pass  # firmware 0.x: 01 02 00 00, sent by Myo Connect before the parameters
        else:
            raise WriteRefusedError(0x0480)  # application error: not a command this firmware knows

    # --- what streams, at what rate -----------------------------------------------------------

    def subscribed(self, handle: int) -> bool:
        return self.subscriptions.get(handle, 0) != 0

    def raw_emg_streaming(self) -> bool:
        return (not self.legacy and self.emg_mode in (2, 3)
                and all(self.subscribed(h) for h in EMG_DATA))

    def hidden_emg_streaming(self) -> bool:
        if self.legacy:
            return self.legacy_streaming and self.subscribed(HIDDEN_EMG)
        return self.emg_mode == 1 and self.subscribed(HIDDEN_EMG)

    def imu_streaming(self) -> bool:
        enabled = self.legacy_streaming if self.legacy else self.imu_mode != 0
        return enabled and self.subscribed(IMU_DATA)

    def classifier_streaming(self) -> bool:
        return not self.legacy and self.classifier_mode != 0 and self.subscribed(CLASSIFIER_EVENT)

    def advertising_data(self) -> bytes:
        """As in a real scan response: a padded short name, flags, and the control service UUID."""
        name = self.name.encode()[:8].ljust(8, b"\x00")
        return bytes([len(name) + 1, 0x08]) + name + b"\x02\x01\x06" + bytes([17, 0x06]) + MYO_UUID
