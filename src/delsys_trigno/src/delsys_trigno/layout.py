"""Which columns of a data-port sample belong to which sensor and quantity, for publishing."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

from delsys_trigno.protocol import ACC_CHANNELS, SENSOR_COUNT, STREAMS, im_aux_layout


@dataclass
class ColumnSet:
    """Columns to take from a stream's rows, with the per-column sensor, name and unit to publish."""

    columns: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    sensor_ids: list = field(default_factory=list)
    names: list = field(default_factory=list)
    units: list = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.columns)

    def take(self, rows: np.ndarray) -> np.ndarray:
        return rows[:, self.columns]


def choose_sensors(requested: Iterable[int], paired: Mapping[int, bool]) -> list:
    """The requested sensors, or every paired one when none are requested."""
    chosen = sorted({int(n) for n in requested})
    for n in chosen:
        if not 1 <= n <= SENSOR_COUNT:
            raise ValueError(f"sensor {n} out of 1..{SENSOR_COUNT}")
    if chosen:
        return chosen
    return [n for n in range(1, SENSOR_COUNT + 1) if paired.get(n, False)]


def emg_columns(sensors: Iterable[int]) -> ColumnSet:
    ids = list(sensors)
    return ColumnSet(np.array([n - 1 for n in ids], dtype=np.intp), ids, ["emg"] * len(ids), ["V"] * len(ids))


def _channel_columns(stream: str, sensors: Iterable[int], channels: Callable[[int], Sequence]) -> ColumnSet:
    """Sensor n's channels k stand in slots per x (n - 1) + k of a frame of `stream`."""
    out = ColumnSet()
    cols = []
    per = STREAMS[stream].values_per_sensor
    for n in sensors:
        for k, (name, unit) in enumerate(channels(n)):
            cols.append(per * (n - 1) + k)
            out.sensor_ids.append(n)
            out.names.append(name)
            out.units.append(unit)
    out.columns = np.array(cols, dtype=np.intp)
    return out


def acc_columns(sensors: Iterable[int]) -> ColumnSet:
    return _channel_columns("acc", sensors, lambda n: ACC_CHANNELS)


def imu_columns(sensors: Iterable[int], modes: Mapping[int, int | None]) -> ColumnSet:
    """IMU-mode sensors give acc/gyro/mag (9 slots), orientation-mode ones a quaternion (first 4 slots)."""

    def channels(n: int) -> Sequence:
        mode = modes.get(n)
        return im_aux_layout(mode) if mode is not None else ()

    return _channel_columns("im_aux", sensors, channels)


def session_columns(
    requested: Iterable[int], paired: Mapping[int, bool], modes: Mapping[int, int | None]
) -> tuple[list, dict[str, ColumnSet]]:
    """The sensors to publish in a session and, per stream, the columns that carry them."""
    sensors = choose_sensors(requested, paired)
    columns = {
        "emg": emg_columns(sensors),
        "im_emg": emg_columns(sensors),
        "acc": acc_columns(sensors),
        "im_aux": imu_columns(sensors, modes),
    }
    return sensors, columns
