"""The base station's sensor slots as the emulator holds them: paired or not, type, mode, inertial slots."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from delsys_trigno.protocol import IMU_MODES, MODE_NAMES, ORIENTATION_MODES, SENSOR_COUNT


@dataclass
class SimSensor:
    paired: bool = True
    type: str = "D"
    mode: int = 40


def sensors_from_config(entries: Sequence[Mapping] | None) -> list[SimSensor]:
    """16 sensors from a list of {sensor: n, paired, type, mode}; unlisted sensors are unpaired."""
    if entries is None:
        return [SimSensor() for _ in range(SENSOR_COUNT)]
    sensors = [SimSensor(paired=False) for _ in range(SENSOR_COUNT)]
    for entry in entries:
        n = int(entry["sensor"])
        if not 1 <= n <= SENSOR_COUNT:
            raise ValueError(f"sensor {n!r} out of 1..{SENSOR_COUNT}")
        mode = int(entry.get("mode", 40))
        if mode not in MODE_NAMES:
            raise ValueError(f"sensor {n}: unknown mode {mode} (known: {sorted(MODE_NAMES)})")
        sensors[n - 1] = SimSensor(bool(entry.get("paired", True)), str(entry.get("type", "D")), mode)
    return sensors


def aux_slots(mode: int, sensor_type: str) -> list[str]:
    """The inertial quantities a sensor reports, in slot order, for its mode."""
    if mode in IMU_MODES:
        return ["acc", "gyro", "mag"]
    if mode in ORIENTATION_MODES:
        return ["quat"]
    if mode == 7:
        return ["acc", "gyro"]
    if mode == 3 or sensor_type in ("D", "A"):
        return ["acc"]
    return []
