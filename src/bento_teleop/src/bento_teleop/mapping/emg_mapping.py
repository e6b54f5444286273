"""EMG to proportional joint velocity: the thesis's rectify-smooth-scale mapping (bento_trigno).

This module is the one home of the EMG smoothing and proportional-control maths; the learners import it
so that the signals they see are the signals the arm is driven by.

The chain, per channel::

    smoothed  = MAV(|x|)                  exponential average (default) or windowed mean absolute value
    amplified = gain * smoothed
    output    = clip((amplified - threshold) / (max - threshold), 0, 1)

and per group (a pair of channel sets, e.g. biceps and triceps)::

    velocity_j = clip(scale_j * (out_plus - out_minus), -bound_j, bound_j)

Batches are numpy arrays of shape (samples, channels), in volts, as the Trigno base station delivers
them, or in a Myo's ADC units (one sample per message; see ``emg_sources``). Stateful filters carry
their state from batch to batch, so splitting a stream into batches of any size gives the same result
as processing it in one piece.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
from scipy.signal import lfilter

from bento_common.validation import ConfigError
from bento_teleop.mapping.emg_schema import (
    COMBINE_MODES,
    channel_names,
    validate_channel,
    validate_filter,
    validate_mapping,
)
from bento_teleop.mapping.emg_sources import EmgSource

#: The thesis's exponential-average weight per EMG sample (2 kHz): a time constant of ~27 samples.
DEFAULT_TAU = 0.037

#: Command rate [Hz] and stale-EMG timeout [s] when a configuration leaves them out (as shipped).
DEFAULT_RATE = 50.0
DEFAULT_STALE_TIMEOUT = 0.1



def rectify(batch: np.ndarray) -> np.ndarray:
    """Full-wave rectification: EMG is a zero-mean carrier whose amplitude carries the information."""
    return np.abs(np.asarray(batch, dtype=np.float64))


def _as_batch(batch: np.ndarray, n_channels: int) -> np.ndarray:
    """Validate a (samples, channels) batch; a non-finite sample would poison filter state forever."""
    data = np.asarray(batch, dtype=np.float64)
    if data.ndim == 1 and n_channels == 1:
        data = data.reshape(-1, 1)
    if data.ndim != 2 or data.shape[1] != n_channels:
        raise ValueError(f"EMG batch must have shape (samples, {n_channels}), got {tuple(np.shape(batch))}")
    if not np.all(np.isfinite(data)):
        raise ValueError("EMG batch holds NaN or infinite samples; it was not applied")
    return data


def _channel_count(n_channels: int) -> int:
    count = int(n_channels)
    if count < 1:
        raise ConfigError(f"filter needs at least one channel, got {n_channels}")
    return count


class ExponentialMav:
    """Rectify and smooth with the thesis's exponential average ``s = (1 - tau) s + tau |x|``.

    One recursive filter per channel, run over whole batches at once (``scipy.signal.lfilter`` along the
    sample axis), with its state carried between batches.
    """

    def __init__(self, n_channels: int, tau: float = DEFAULT_TAU) -> None:
        validate_filter({"type": "exponential", "tau": tau})
        self.n_channels = _channel_count(n_channels)
        self.tau = float(tau)
        self._b = np.array([self.tau])
        self._a = np.array([1.0, -(1.0 - self.tau)])
        self.reset()

    def reset(self, value: Sequence[float] | None = None) -> None:
        """Restart the average at ``value`` (default 0: no activation)."""
        start = np.zeros(self.n_channels) if value is None else np.asarray(value, dtype=np.float64)
        if start.shape != (self.n_channels,):
            raise ValueError(f"reset value must have {self.n_channels} entries")
        self._value = start.copy()

    @property
    def value(self) -> np.ndarray:
        """The smoothed value of each channel after the last sample seen, shape (channels,)."""
        return self._value.copy()

    def filter(self, batch: np.ndarray) -> np.ndarray:
        """Smoothed |x| for every sample of ``batch`` (samples x channels), continuing the stream."""
        data = _as_batch(batch, self.n_channels)
        if data.shape[0] == 0:
            return np.zeros((0, self.n_channels))
        zi = ((1.0 - self.tau) * self._value).reshape(1, -1)
        smoothed, _ = lfilter(self._b, self._a, np.abs(data), axis=0, zi=zi)
        self._value = smoothed[-1].copy()
        return smoothed

    def spec(self) -> dict[str, Any]:
        """The ``filter`` configuration section that rebuilds this filter."""
        return {"type": "exponential", "tau": self.tau}


class WindowedMav:
    """Rectify and smooth with a sliding mean absolute value over the last ``window`` samples.

    The window starts filled with zeros, so the output ramps up over the first ``window`` samples of a
    stream exactly as it does after a reset; the last ``window - 1`` samples are carried between batches.
    """

    def __init__(self, n_channels: int, window: int) -> None:
        validate_filter({"type": "window", "window": window})
        self.n_channels = _channel_count(n_channels)
        self.window = int(window)
        self.reset()

    def reset(self) -> None:
        """Forget the history: the window is all zeros again."""
        self._history = np.zeros((self.window - 1, self.n_channels))
        self._value = np.zeros(self.n_channels)

    @property
    def value(self) -> np.ndarray:
        """The mean absolute value over the window ending at the last sample seen, shape (channels,)."""
        return self._value.copy()

    def filter(self, batch: np.ndarray) -> np.ndarray:
        """Windowed mean |x| for every sample of ``batch`` (samples x channels), continuing the stream."""
        data = _as_batch(batch, self.n_channels)
        n = data.shape[0]
        if n == 0:
            return np.zeros((0, self.n_channels))
        stream = np.concatenate([self._history, np.abs(data)], axis=0)
        cumulative = np.concatenate([np.zeros((1, self.n_channels)), np.cumsum(stream, axis=0)], axis=0)
        w = self.window
        # Output k covers stream[k : k + w], i.e. the window ending at batch sample k.
        smoothed = (cumulative[w : w + n] - cumulative[0:n]) / w
        if w > 1:
            self._history = stream[-(w - 1) :].copy()
        self._value = smoothed[-1].copy()
        return smoothed

    def spec(self) -> dict[str, Any]:
        """The ``filter`` configuration section that rebuilds this filter."""
        return {"type": "window", "window": self.window}


def make_filter(spec: Mapping[str, Any], n_channels: int) -> ExponentialMav | WindowedMav:
    """Build the smoothing filter a configuration's ``filter`` section describes.

    ``{"type": "exponential", "tau": 0.037}`` (the thesis's default) or ``{"type": "window", "window": N}``
    (N samples; 200 samples is 100 ms at 2 kHz).
    """
    validate_filter(spec)
    if spec.get("type", "exponential") == "window":
        return WindowedMav(n_channels, spec["window"])
    return ExponentialMav(n_channels, float(spec.get("tau", DEFAULT_TAU)))


def scale_to_unit(x: np.ndarray, threshold: np.ndarray, maximum: np.ndarray) -> np.ndarray:
    """Map ``x`` linearly from [threshold, maximum] to [0, 1], capped at both ends.

    Below threshold the muscle is at rest (0, no motion); at and above max it is fully active (1). The
    arguments broadcast, so a row of per-channel thresholds scales a whole (samples x channels) array.
    """
    x = np.asarray(x, dtype=np.float64)
    threshold = np.asarray(threshold, dtype=np.float64)
    maximum = np.asarray(maximum, dtype=np.float64)
    if np.any(maximum <= threshold):
        raise ValueError("scale_to_unit needs maximum > threshold")
    return np.clip((x - threshold) / (maximum - threshold), 0.0, 1.0)


@dataclass
class ChannelSettings:
    """One EMG channel: which Trigno sensor it reads, and its gain, threshold and max.

    ``threshold`` and ``maximum`` are in amplified units (gain x volts).
    """

    name: str
    sensor: int
    gain: float
    threshold: float
    maximum: float

    def validate(self) -> None:
        """The preset's own check of a channel, so a retuned channel meets the rules a loaded one does."""
        validate_channel(self.to_config())

    def to_config(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "sensor": int(self.sensor),
            "gain": float(self.gain),
            "threshold": float(self.threshold),
            "max": float(self.maximum),
        }


@dataclass
class JointScale:
    """A joint a group drives: velocity = scale x (out+ - out-) [rad/s], capped at +/- bound [rad/s]."""

    name: str
    scale: float
    bound: float

    def to_config(self) -> dict[str, Any]:
        return {"name": self.name, "scale": float(self.scale), "bound": float(self.bound)}


@dataclass
class ProportionalGroup:
    """A pair of channel sets driving one or more joints: ``positive`` moves them +, ``negative`` -.

    Each side is a list of channel indices (the thesis used two sensors per muscle); a side's output is
    the mean (or max) of its channels' [0, 1] outputs.
    """

    name: str
    positive: list[int]
    negative: list[int]
    joints: list[JointScale]
    combine: str = "mean"
    _scales: np.ndarray = field(init=False, repr=False)
    _bounds: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.combine not in COMBINE_MODES:
            raise ConfigError(
                f"group {self.name!r}: combine must be one of {list(COMBINE_MODES)}, got {self.combine!r}"
            )
        if not self.positive and not self.negative:
            raise ConfigError(f"group {self.name!r}: needs at least one positive or negative channel")
        if not self.joints:
            raise ConfigError(f"group {self.name!r}: needs at least one joint")
        self._scales = np.array([j.scale for j in self.joints], dtype=np.float64)
        self._bounds = np.array([j.bound for j in self.joints], dtype=np.float64)

    def _side(self, outputs: np.ndarray, indices: list[int]) -> float:
        if not indices:
            return 0.0
        selected = outputs[indices]
        return float(selected.max() if self.combine == "max" else selected.mean())

    def drive(self, outputs: np.ndarray) -> float:
        """The signed group command out+ - out- in [-1, 1] from all channels' [0, 1] outputs."""
        outputs = np.asarray(outputs, dtype=np.float64)
        return self._side(outputs, self.positive) - self._side(outputs, self.negative)

    def velocities(self, outputs: np.ndarray) -> np.ndarray:
        """Each joint's velocity [rad/s]: its scale times the group command, within its bound."""
        return np.clip(self._scales * self.drive(outputs), -self._bounds, self._bounds)


class EmgMapping:
    """The whole bento_trigno mapping: channel filters, per-channel scaling, and the groups.

    Feed it EMG batches with :meth:`update`; read :attr:`amplified`, :meth:`outputs` and
    :meth:`joint_velocities` whenever a command is due. Build it from a configuration dict (the YAML in
    ``config/bento_trigno.yaml``) with :meth:`from_config`, which checks every setting against the
    preset's schema (the one check of each); :meth:`to_config` gives the dict back with the current
    (tuned) gains, thresholds and maxima.
    """

    def __init__(
        self,
        channels: Sequence[ChannelSettings],
        groups: Sequence[ProportionalGroup],
        filter_spec: Mapping[str, Any] | None = None,
        rate: float = DEFAULT_RATE,
        stale_timeout: float = DEFAULT_STALE_TIMEOUT,
        source: EmgSource | None = None,
    ) -> None:
        for group in groups:
            for index in list(group.positive) + list(group.negative):
                if not (0 <= index < len(channels)):
                    raise ConfigError(f"group {group.name!r}: channel index {index} out of range")
        self.channels = list(channels)
        self.groups = list(groups)
        self.source = source or EmgSource()
        self.rate = float(rate)
        self.stale_timeout = float(stale_timeout)
        self.filter = make_filter(
            dict(filter_spec) if filter_spec is not None else {"type": "exponential"}, len(channels)
        )
        self._refresh_settings()

    # --- configuration -------------------------------------------------------------------------------

    @classmethod
    def from_config(cls, config: Mapping[str, Any], source: str | None = None) -> EmgMapping:
        """Build a mapping from a configuration dict, after listing every problem of it at once."""
        validate_mapping(config, source)
        channels = [ChannelSettings(c["name"], c["sensor"], float(c["gain"]), float(c["threshold"]),
                                    float(c["max"])) for c in config["channels"]]
        index = {c.name: i for i, c in enumerate(channels)}
        groups = [
            ProportionalGroup(
                name=g["name"],
                positive=[index[n] for n in channel_names(g.get("positive"))],
                negative=[index[n] for n in channel_names(g.get("negative"))],
                joints=[JointScale(j["name"], float(j["scale"]), float(j["bound"])) for j in g["joints"]],
                combine=g.get("combine", "mean"),
            )
            for g in config["groups"]
        ]
        filter_spec = config.get("filter", {"type": "exponential", "tau": DEFAULT_TAU})
        return cls(channels, groups, filter_spec=filter_spec,
                   rate=float(config.get("rate", DEFAULT_RATE)),
                   stale_timeout=float(config.get("stale_timeout", DEFAULT_STALE_TIMEOUT)),
                   source=EmgSource.from_config(config.get("source")))

    def to_config(self) -> dict[str, Any]:
        """The configuration dict of this mapping, with the current channel settings (for saving)."""
        source = {} if self.source == EmgSource() else {"source": self.source.to_config()}
        return {
            "rate": self.rate,
            "stale_timeout": self.stale_timeout,
            **source,
            "filter": self.filter.spec(),
            "channels": [c.to_config() for c in self.channels],
            "groups": [
                {
                    "name": g.name,
                    "positive": [self.channels[i].name for i in g.positive],
                    "negative": [self.channels[i].name for i in g.negative],
                    "combine": g.combine,
                    "joints": [j.to_config() for j in g.joints],
                }
                for g in self.groups
            ],
        }

    def set_channel(
        self,
        index: int,
        gain: float | None = None,
        threshold: float | None = None,
        maximum: float | None = None,
    ) -> None:
        """Retune one channel; the change is validated whole and not applied if it is invalid."""
        current = self.channels[index]
        candidate = ChannelSettings(
            current.name,
            current.sensor,
            current.gain if gain is None else float(gain),
            current.threshold if threshold is None else float(threshold),
            current.maximum if maximum is None else float(maximum),
        )
        candidate.validate()
        self.channels[index] = candidate
        self._refresh_settings()

    def _refresh_settings(self) -> None:
        self._gains = np.array([c.gain for c in self.channels])
        self._thresholds = np.array([c.threshold for c in self.channels])
        self._maxima = np.array([c.maximum for c in self.channels])
        self._sensors = np.array([c.sensor for c in self.channels], dtype=np.int64)

    # --- signal path ---------------------------------------------------------------------------------

    @property
    def channel_names(self) -> list[str]:
        return [c.name for c in self.channels]

    @property
    def joint_names(self) -> list[str]:
        return [j.name for g in self.groups for j in g.joints]

    @property
    def thresholds(self) -> np.ndarray:
        return self._thresholds.copy()

    @property
    def maxima(self) -> np.ndarray:
        return self._maxima.copy()

    def column_indices(self, sensor_ids: Sequence[int]) -> np.ndarray:
        """The batch column of each configured channel, given the batch's per-column Trigno sensor ids."""
        ids = [int(s) for s in sensor_ids]
        missing = [int(s) for s in self._sensors if int(s) not in ids]
        if missing:
            raise ValueError(f"EMG batch carries no column for sensors {missing} (it has {ids})")
        return np.array([ids.index(int(s)) for s in self._sensors], dtype=np.int64)

    def update(self, batch: np.ndarray, sensor_ids: Sequence[int] | None = None) -> np.ndarray:
        """Filter a batch of raw EMG [V]; returns the smoothed (samples x channels) signal.

        With ``sensor_ids`` (one per batch column) the configured channels are picked out by sensor
        number; without, the batch's columns must be the channels in configuration order.
        """
        data = np.asarray(batch, dtype=np.float64)
        if sensor_ids is not None:
            if data.ndim != 2 or data.shape[1] != len(sensor_ids):
                raise ValueError(f"EMG batch has shape {tuple(data.shape)} but {len(sensor_ids)} sensor ids")
            data = data[:, self.column_indices(sensor_ids)]
        return self.filter.filter(data)

    def reset(self) -> None:
        """Forget the filter state (e.g. after the EMG stream stalled): all channels at rest."""
        self.filter.reset()

    @property
    def smoothed(self) -> np.ndarray:
        """Rectified, smoothed EMG of each channel [V], shape (channels,)."""
        return self.filter.value

    @property
    def amplified(self) -> np.ndarray:
        """gain x smoothed, the signal the threshold and max are set against, shape (channels,)."""
        return self._gains * self.filter.value

    def outputs(self) -> np.ndarray:
        """Each channel's activation in [0, 1]: amplified scaled between its threshold and max."""
        return scale_to_unit(self.amplified, self._thresholds, self._maxima)

    def group_drives(self) -> np.ndarray:
        """Each group's signed command out+ - out- in [-1, 1]."""
        outputs = self.outputs()
        return np.array([g.drive(outputs) for g in self.groups])

    def joint_velocities(self) -> tuple[list[str], np.ndarray]:
        """(joint names, velocities [rad/s]) of every joint the groups drive, within each joint's bound."""
        outputs = self.outputs()
        if not self.groups:
            return [], np.zeros(0)
        velocities = np.concatenate([g.velocities(outputs) for g in self.groups])
        return self.joint_names, velocities
