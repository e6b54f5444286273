"""Signal sources for the base-station emulator.

`SyntheticSignal` makes surface-EMG-like band-limited noise whose amplitude follows a per-sensor
activation (0 = rest, 1 = strong contraction), and inertial data of a sensor rolled about its x axis,
so a training-wrist roll can be emulated. `FileSignal` replays recorded EMG. `CounterSignal` encodes
each sample's index in its values so that loss and misalignment can be checked exactly.
"""

from __future__ import annotations

import os
import threading
from typing import Dict, Iterable, Mapping

import numpy as np
from scipy import signal as sps

from bento_common.validation import read_yaml_mapping
from delsys_trigno.config import preset_path
from delsys_trigno.protocol import EMG_RANGE_VOLTS, SENSOR_COUNT

AuxBlock = Dict[
    str, np.ndarray
]  # "acc" (n,16,3) g, "gyro" (n,16,3) deg/s, "mag" (n,16,3) uT, "quat" (n,16,4)

# The synthetic signal's defaults are those of the shipped emulator preset (one home for them).
DEFAULTS = read_yaml_mapping(preset_path("trigno_sim.yaml"), "trigno_sim preset")["synthetic"]


def _levels(mapping: Mapping) -> dict[int, float]:
    out = {}
    for key, value in dict(mapping).items():
        sensor = int(key)
        if not 1 <= sensor <= SENSOR_COUNT:
            raise ValueError(f"activation given for sensor {key!r}; sensors are 1..{SENSOR_COUNT}")
        level = float(value)
        if not 0.0 <= level <= 1.0 or level != level:
            raise ValueError(f"activation of sensor {sensor} must be within [0, 1], got {value!r}")
        out[sensor] = level
    return out


class SyntheticSignal:
    """EMG: unit-RMS band-pass noise x (rest_rms + activation x (active_rms - rest_rms)), clipped."""

    def __init__(self, emg_rate: float, config: Mapping | None = None) -> None:
        cfg = dict(DEFAULTS)
        cfg.update(dict(config or {}))
        self.config = cfg
        self.emg_rate = float(emg_rate)
        self._rng = np.random.default_rng(int(cfg["seed"]))
        self._lock = threading.Lock()
        lo, hi = (float(f) for f in cfg["band_hz"])
        hi = min(hi, 0.45 * self.emg_rate)
        self._sos = sps.butter(
            int(cfg["filter_order"]), [lo, hi], btype="bandpass", fs=self.emg_rate, output="sos"
        )
        _, response = sps.sosfreqz(self._sos, worN=4096)
        self._unit = 1.0 / float(np.sqrt(np.mean(np.abs(response) ** 2)))
        self._zi = np.zeros((self._sos.shape[0], 2, SENSOR_COUNT))
        self.rest_rms = float(cfg["rest_rms"])
        self.active_rms = float(cfg["active_rms"])
        self._override: dict[int, float] = _levels(cfg["activation"])
        self._profile: list[tuple[float, dict[int, float]]] = sorted(
            (float(step["at"]), _levels(step["levels"])) for step in cfg["profile"]
        )
        self._profile_period = float(cfg["profile_period"])
        roll = dict(DEFAULTS["roll"])
        roll.update(dict(cfg["roll"] or {}))
        self._roll_sensors = [int(s) for s in roll["sensors"]]
        self._roll_amplitude = np.radians(float(roll["amplitude_deg"]))
        self._roll_offset = np.radians(float(roll["offset_deg"]))
        self._roll_period = float(roll["period"])
        self._roll_fixed: dict[int, float] = {}
        self._mag = np.asarray(cfg["mag_field"], dtype=float)
        self._emg_index = 0

    # -- run-time control ----------------------------------------------------------------------
    def set_activation(self, levels: Mapping) -> None:
        """Fix the activation of some sensors (0..1) from now on, overriding the profile for them."""
        parsed = _levels(levels)
        with self._lock:
            self._override.update(parsed)

    def clear_activation(self, sensors: Iterable[int] | None = None) -> None:
        with self._lock:
            if sensors is None:
                self._override.clear()
            for s in sensors or ():
                self._override.pop(int(s), None)

    def set_roll(self, sensor: int, radians: float | None) -> None:
        """Hold a sensor at a fixed roll angle; None returns it to the configured roll profile."""
        with self._lock:
            if radians is None:
                self._roll_fixed.pop(int(sensor), None)
            else:
                self._roll_fixed[int(sensor)] = float(radians)

    def activation(self, t: float) -> np.ndarray:
        """Activation of the 16 sensors at time t (s since streaming started)."""
        levels = np.zeros(SENSOR_COUNT)
        if self._profile:
            tp = t % self._profile_period if self._profile_period > 0 else t
            for at, step in self._profile:
                if at > tp:
                    break
                for s, v in step.items():
                    levels[s - 1] = v
        with self._lock:
            for s, v in self._override.items():
                levels[s - 1] = v
        return levels

    def roll(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Roll angle (rad) and rate (rad/s) of each sensor, shape (n, 16)."""
        t = np.asarray(t, dtype=float)
        angle = np.zeros((len(t), SENSOR_COUNT))
        rate = np.zeros_like(angle)
        w = 2.0 * np.pi / self._roll_period if self._roll_period > 0 else 0.0
        for s in self._roll_sensors:
            angle[:, s - 1] = self._roll_offset + self._roll_amplitude * np.sin(w * t)
            rate[:, s - 1] = self._roll_amplitude * w * np.cos(w * t)
        with self._lock:
            for s, a in self._roll_fixed.items():
                angle[:, s - 1] = a
                rate[:, s - 1] = 0.0
        return angle, rate

    # -- blocks --------------------------------------------------------------------------------
    def seek(self, emg_index: int, aux_index: int) -> None:
        """Continue at these sample indices: the base station acquired on while nobody was connected."""
        self._emg_index = int(emg_index)

    def emg(self, n: int) -> np.ndarray:
        t = self._emg_index / self.emg_rate
        self._emg_index += n
        white = self._rng.standard_normal((n, SENSOR_COUNT))
        shaped, self._zi = sps.sosfilt(self._sos, white, axis=0, zi=self._zi)
        amplitude = self.rest_rms + self.activation(t) * (self.active_rms - self.rest_rms)
        return np.clip(shaped * self._unit * amplitude, -EMG_RANGE_VOLTS, EMG_RANGE_VOLTS)

    def aux(self, t: np.ndarray) -> AuxBlock:
        angle, rate = self.roll(t)
        n = len(angle)
        c, s = np.cos(angle), np.sin(angle)
        acc = np.stack([np.zeros_like(c), s, c], axis=-1)
        acc += self._rng.normal(0.0, float(self.config["acc_noise"]), acc.shape)
        gyro = np.zeros((n, SENSOR_COUNT, 3))
        gyro[..., 0] = np.degrees(rate)
        gyro += self._rng.normal(0.0, float(self.config["gyro_noise"]), gyro.shape)
        mx, my, mz = self._mag
        # The world field seen in a frame rolled by `angle` about x (R_x(angle) transposed).
        mag = np.stack([np.full_like(c, mx), c * my + s * mz, -s * my + c * mz], axis=-1)
        quat = np.stack([np.cos(angle / 2), np.sin(angle / 2), np.zeros_like(c), np.zeros_like(c)], axis=-1)
        return {"acc": acc, "gyro": gyro, "mag": mag, "quat": quat}


class FileSignal(SyntheticSignal):
    """Replays EMG (volts) from an .npz (array "emg", optional "acc" in g) or a CSV, looping at the end.

    Inertial data not in the file comes from the synthetic roll model.
    """

    def __init__(self, path: str, emg_rate: float, config: Mapping | None = None) -> None:
        super().__init__(emg_rate, config)
        self.path = path
        self._acc: np.ndarray | None = None
        if path.endswith(".npz"):
            with np.load(path) as data:
                if "emg" not in data:
                    raise ValueError(f"{path} has no 'emg' array (samples x channels, volts)")
                emg = np.asarray(data["emg"], dtype=float)
                if "acc" in data:
                    self._acc = np.asarray(data["acc"], dtype=float).reshape(-1, SENSOR_COUNT, 3)
        else:
            emg = _load_csv(path)
        if emg.ndim != 2 or not 1 <= emg.shape[1] <= SENSOR_COUNT or len(emg) == 0:
            raise ValueError(
                f"{path}: EMG must be samples x 1..{SENSOR_COUNT} channels, got shape {emg.shape}"
            )
        if not np.all(np.isfinite(emg)):
            raise ValueError(f"{path}: EMG holds NaN or infinite values")
        self._emg = np.zeros((len(emg), SENSOR_COUNT))
        self._emg[:, : emg.shape[1]] = np.clip(emg, -EMG_RANGE_VOLTS, EMG_RANGE_VOLTS)
        self._aux_index = 0

    def seek(self, emg_index: int, aux_index: int) -> None:
        self._emg_index, self._aux_index = int(emg_index), int(aux_index)

    def emg(self, n: int) -> np.ndarray:
        rows = np.arange(self._emg_index, self._emg_index + n) % len(self._emg)
        self._emg_index += n
        return self._emg[rows]

    def aux(self, t: np.ndarray) -> AuxBlock:
        block = super().aux(t)
        if self._acc is not None:
            rows = np.arange(self._aux_index, self._aux_index + len(t)) % len(self._acc)
            block["acc"] = self._acc[rows]
        self._aux_index += len(t)
        return block


def _load_csv(path: str) -> np.ndarray:
    if not os.path.exists(path):
        raise ValueError(f"signal file {path} does not exist")
    with open(path) as handle:
        first = handle.readline()
    header = 1 if any(ch.isalpha() for ch in first.replace("e-", "").replace("E-", "")) else 0
    data = np.loadtxt(path, delimiter=",", skiprows=header, ndmin=2)
    return data


COUNTER_MODULUS = 8192
COUNTER_EMG_STEP = 2.0e-6  # V per count: +-8.2 mV
COUNTER_AUX_STEP = 1.0e-3  # g (or deg/s, uT, 1) per count


def counter_values(index: np.ndarray, columns: int, step: float) -> np.ndarray:
    """Value of column j of sample i: ((i + 7 j) mod 8192 - 4096) x step."""
    code = (np.asarray(index)[:, None] + 7 * np.arange(columns)[None, :]) % COUNTER_MODULUS
    return (code - COUNTER_MODULUS // 2) * step


def counter_index(values: np.ndarray, step: float) -> np.ndarray:
    """The sample index (mod 8192) that column 0 of each row encodes."""
    return (
        np.round(np.asarray(values)[:, 0] / step).astype(np.int64) + COUNTER_MODULUS // 2
    ) % COUNTER_MODULUS


class CounterSignal:
    """Each value encodes (sample index, column): any lost, repeated or shifted byte shows."""

    def __init__(self, emg_rate: float, config: Mapping | None = None) -> None:
        self.emg_rate = emg_rate
        self._emg_index = 0
        self._aux_index = 0

    def set_activation(self, levels: Mapping) -> None:
        _levels(levels)

    def clear_activation(self, sensors: Iterable[int] | None = None) -> None:
        return None

    def set_roll(self, sensor: int, radians: float | None) -> None:
        return None

    def seek(self, emg_index: int, aux_index: int) -> None:
        self._emg_index, self._aux_index = int(emg_index), int(aux_index)

    def emg(self, n: int) -> np.ndarray:
        idx = np.arange(self._emg_index, self._emg_index + n)
        self._emg_index += n
        return counter_values(idx, SENSOR_COUNT, COUNTER_EMG_STEP)

    def aux(self, t: np.ndarray) -> AuxBlock:
        n = len(t)
        idx = np.arange(self._aux_index, self._aux_index + n)
        self._aux_index += n
        flat = counter_values(idx, SENSOR_COUNT * 9, COUNTER_AUX_STEP).reshape(n, SENSOR_COUNT, 9)
        return {"acc": flat[..., 0:3], "gyro": flat[..., 3:6], "mag": flat[..., 6:9], "quat": flat[..., 0:4]}


def make_signal(kind: str, emg_rate: float, config: Mapping | None = None, path: str = ""):
    """kind: "synthetic", "counter" or "file" (then `path` is an .npz or .csv)."""
    if kind == "synthetic":
        return SyntheticSignal(emg_rate, config)
    if kind == "counter":
        return CounterSignal(emg_rate, config)
    if kind == "file":
        if not path:
            raise ValueError("signal 'file' needs a path to an .npz or .csv of EMG channels")
        return FileSignal(path, emg_rate, config)
    raise ValueError(f"unknown signal source {kind!r} (synthetic, counter or file)")
