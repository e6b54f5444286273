"""The Myo's GATT handles, commands and data formats, as the host sees them (myohw.h and myo-raw).

Handles are fixed in the Myo firmware, so the client addresses them directly and needs no GATT
discovery. A notification's value is decoded here into SI or into the enumerations the messages use.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

# The Myo's control service UUID as it appears in advertising data (least significant byte first).
SERVICE_UUID = bytes.fromhex("4248124a7f2c4847b9de04a9010006d5")

DEVICE_NAME = 0x03
BATTERY = 0x11
BATTERY_CCCD = 0x12
FIRMWARE = 0x17
COMMAND = 0x19
IMU = 0x1C
IMU_CCCD = 0x1D
CLASSIFIER = 0x23
CLASSIFIER_CCCD = 0x24
PREPROCESSED_EMG = 0x27
PREPROCESSED_EMG_CCCD = 0x28
RAW_EMG = (0x2B, 0x2E, 0x31, 0x34)  # EmgData0..3, sent in turn
RAW_EMG_CCCD = tuple(h + 1 for h in RAW_EMG)

NOTIFY = b"\x01\x00"
INDICATE = b"\x02\x00"

# emg_mode byte of the set-mode command. 1 is not in myohw.h: the "hidden" preprocessed stream.
EMG_MODES = {"none": 0, "preprocessed": 1, "filtered": 2, "raw": 3}
EMG_RATE = {"preprocessed": 50.0, "filtered": 200.0, "raw": 200.0}
IMU_RATE = 50.0
IMU_MODE_DATA = 1
CLASSIFIER_ON = 1

QUATERNION_SCALE = 16384.0
ACCELEROMETER_SCALE = 2048.0  # per g
GYROSCOPE_SCALE = 16.0  # per deg/s
STANDARD_GRAVITY = 9.80665

# Classifier event types and values (myohw.h).
ARM_SYNCED, ARM_UNSYNCED, POSE, UNLOCKED, LOCKED, SYNC_FAILED = 1, 2, 3, 4, 5, 6
ARM_RIGHT, ARM_LEFT, ARM_UNKNOWN_DEVICE = 1, 2, 0xFF
XDIR_TOWARD_WRIST, XDIR_TOWARD_ELBOW = 1, 2
POSE_UNKNOWN = 255
POSES = {0: "rest", 1: "fist", 2: "wave_in", 3: "wave_out", 4: "fingers_spread", 5: "thumb_to_pinky",
         255: "unknown"}


def set_mode(emg_mode: str, imu_mode: int = IMU_MODE_DATA, classifier_mode: int = CLASSIFIER_ON) -> bytes:
    return bytes([0x01, 3, EMG_MODES[emg_mode], imu_mode, classifier_mode])


def never_sleep() -> bytes:
    """Sleep mode 1: the armband stays connected while it lies still (otherwise it sleeps after ~30 s)."""
    return bytes([0x09, 1, 1])


def vibrate(length: int) -> bytes:
    if length not in (1, 2, 3):
        raise ValueError(f"vibration length must be 1 (short), 2 (medium) or 3 (long), got {length!r}")
    return bytes([0x03, 1, length])


def set_leds(logo: tuple, line: tuple) -> bytes:
    colours = [*logo, *line]
    if len(colours) != 6 or not all(isinstance(c, int) and 0 <= c <= 255 for c in colours):
        raise ValueError("LED colours are two RGB triples of integers 0-255")
    return bytes([0x06, 6, *colours])


def legacy_stream_parameters(emg_hz: int = 50, imu_hz: int = 50) -> bytes:
    """The sensor parameters firmware 0.x needs before it sends anything (Myo Connect's values)."""
    base = 1000
    return struct.pack("<BBBBHBBBBB", 2, 9, 2, 1, base, 100, base // emg_hz, imu_hz, 0, 0)


@dataclass(frozen=True)
class Firmware:
    major: int
    minor: int
    patch: int
    hardware: int

    @property
    def legacy(self) -> bool:
        return self.major == 0

    def __str__(self) -> str:
        return f"{self.major}.{self.minor}.{self.patch}.{self.hardware}"


def firmware(value: bytes) -> Firmware:
    if len(value) != 8:
        raise ValueError(f"firmware version must be 8 bytes, got {len(value)}")
    return Firmware(*struct.unpack("<4H", value))


@dataclass(frozen=True)
class ImuSample:
    orientation: tuple  # (x, y, z, w), unit quaternion
    linear_acceleration: tuple  # m/s^2
    angular_velocity: tuple  # rad/s
    quaternion_norm: float = 1.0  # of the quaternion as sent: the armband sends a unit quaternion


def imu(value: bytes) -> ImuSample:
    """20 bytes: quaternion w, x, y, z (/16384), accelerometer (/2048 g), gyroscope (/16 deg/s).

    The orientation is normalised; `quaternion_norm` keeps the norm as sent, which a consumer checks
    against 1 (the armband's orientation is a unit quaternion), as the session does.
    """
    if len(value) != 20:
        raise ValueError(f"IMU value must be 20 bytes, got {len(value)}")
    raw = struct.unpack("<10h", value)
    w, x, y, z = (v / QUATERNION_SCALE for v in raw[:4])
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if norm == 0.0:
        raise ValueError("IMU quaternion is all zero")
    g = STANDARD_GRAVITY / ACCELEROMETER_SCALE
    rad = math.pi / 180.0 / GYROSCOPE_SCALE
    return ImuSample(
        orientation=(x / norm, y / norm, z / norm, w / norm),
        linear_acceleration=tuple(v * g for v in raw[4:7]),
        angular_velocity=tuple(v * rad for v in raw[7:10]),
        quaternion_norm=norm,
    )


def raw_emg(value: bytes) -> tuple[tuple, tuple]:
    """16 bytes on EmgData0..3: two consecutive samples of 8 signed pods."""
    if len(value) != 16:
        raise ValueError(f"EMG value must be 16 bytes, got {len(value)}")
    return struct.unpack("<8b", value[:8]), struct.unpack("<8b", value[8:])


def preprocessed_emg(value: bytes) -> tuple[tuple, int]:
    """17 bytes on 0x27: 8 unsigned pods and the "moving" byte."""
    if len(value) != 17:
        raise ValueError(f"preprocessed EMG value must be 17 bytes, got {len(value)}")
    values = struct.unpack("<8HB", value)
    return values[:8], values[8]


@dataclass(frozen=True)
class ClassifierEvent:
    kind: int
    arm: int = 0  # message enumeration: 0 unknown, 1 right, 2 left
    xdir: int = 0  # 0 unknown, 1 toward wrist, 2 toward elbow
    pose: int = POSE_UNKNOWN


def classifier(value: bytes) -> ClassifierEvent:
    """3 bytes (firmware 0.x) or 6 bytes (1.x): type, value, x direction, then unlock/sync fields."""
    if len(value) not in (3, 6):
        raise ValueError(f"classifier value must be 3 or 6 bytes, got {len(value)}")
    kind, val, xdir = value[0], value[1], value[2]
    if kind == ARM_SYNCED:
        arm = val if val in (ARM_RIGHT, ARM_LEFT) else 0  # 0xFF: the armband does not know
        direction = xdir if xdir in (XDIR_TOWARD_WRIST, XDIR_TOWARD_ELBOW) else 0
        return ClassifierEvent(kind, arm, direction)
    if kind == POSE:
        return ClassifierEvent(kind, pose=val if val in POSES else POSE_UNKNOWN)
    return ClassifierEvent(kind)


def battery(value: bytes) -> int:
    if len(value) != 1:
        raise ValueError(f"battery level must be 1 byte, got {len(value)}")
    return value[0]
