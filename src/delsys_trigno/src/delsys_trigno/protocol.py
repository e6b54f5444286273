"""Facts of the Trigno SDK TCP protocol, kept in one place so the client and the emulator agree.

Sources are collected in the project's sensor-protocol reference: the command port speaks ASCII
commands and replies framed by two CR/LF pairs; the data ports stream little-endian IEEE float32
values, sample-major and channel-interleaved, in 13.5 ms frames.
"""

from __future__ import annotations

from dataclasses import dataclass

LINE_END = b"\r\n"
TERMINATOR = b"\r\n\r\n"
BANNER_PREFIX = "Delsys Trigno System Digital Protocol Version"

REPLY_OK = "OK"
REPLY_INVALID = "INVALID COMMAND"
REPLY_CANNOT_COMPLETE = "CANNOT COMPLETE"
ASYNC_STOPPED = "STOPPED"

SENSOR_COUNT = 16
BYTES_PER_VALUE = 4
FRAME_INTERVAL = 0.0135
EMG_SAMPLES_PER_FRAME = 27  # upsampled / backwards-compatible: 27 / 13.5 ms = 2000 Hz
EMG_SAMPLES_PER_FRAME_NATIVE = 26  # native Avanti: 26 / 13.5 ms = 1925.93 Hz
AUX_SAMPLES_PER_FRAME = 2  # 2 / 13.5 ms = 148.148 Hz

EMG_RANGE_VOLTS = 0.011


@dataclass(frozen=True)
class StreamSpec:
    """One data port: what it carries and how many float32 values each sensor owns in a sample.

    The port numbers are settings (the presets in config/), not facts of the stream.
    """

    name: str
    values_per_sensor: int
    kind: str  # "emg" or "aux"

    @property
    def channels(self) -> int:
        return self.values_per_sensor * SENSOR_COUNT

    @property
    def sample_bytes(self) -> int:
        return self.channels * BYTES_PER_VALUE


STREAMS: dict[str, StreamSpec] = {
    "emg": StreamSpec("emg", 1, "emg"),
    "acc": StreamSpec("acc", 3, "aux"),
    "im_emg": StreamSpec("im_emg", 1, "emg"),
    "im_aux": StreamSpec("im_aux", 9, "aux"),
}

# Sensor modes as reported by `SENSOR n MODE?` (codes as used by the public clients).
MODE_NAMES: dict[int, str] = {
    3: "EMG+ACC",
    7: "EMG+GYRO",
    40: "EMG",
    65: "EMG+IMU",
    66: "EMG+ORIENTATION",
    609: "IMU",
}
IMU_MODES = frozenset({65, 609})
ORIENTATION_MODES = frozenset({66})

SENSOR_TYPES: dict[str, str] = {
    "D": "standard",
    "L": "IM",
    "A": "legacy",
    "O": "Avanti",
    "K": "analog input",
}

ACC_CHANNELS: tuple[tuple[str, str], ...] = (("acc_x", "g"), ("acc_y", "g"), ("acc_z", "g"))
GYRO_CHANNELS: tuple[tuple[str, str], ...] = (("gyro_x", "deg/s"), ("gyro_y", "deg/s"), ("gyro_z", "deg/s"))
MAG_CHANNELS: tuple[tuple[str, str], ...] = (("mag_x", "uT"), ("mag_y", "uT"), ("mag_z", "uT"))
IMU_CHANNELS = ACC_CHANNELS + GYRO_CHANNELS + MAG_CHANNELS
ORIENTATION_CHANNELS: tuple[tuple[str, str], ...] = (
    ("quat_w", "1"),
    ("quat_x", "1"),
    ("quat_y", "1"),
    ("quat_z", "1"),
)


def im_aux_layout(mode: int) -> tuple[tuple[str, str], ...]:
    """Names and units of the leading slots a sensor fills in its 9 values on the IM AUX port.

    IMU modes fill ACC, GYRO and MAG; orientation mode fills a unit quaternion (w, x, y, z) in the
    first four slots. Other modes give nothing for the IMU topic.
    """
    if mode in IMU_MODES:
        return IMU_CHANNELS
    if mode in ORIENTATION_MODES:
        return ORIENTATION_CHANNELS
    return ()
