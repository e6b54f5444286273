"""The latest value of every state signal and cumulant, fed message by message.

The gvf node calls the ``on_*`` methods from its subscriber callbacks and the offline replay calls them
for a bag's messages, in time order, so both see exactly the same values at an update. Messages are
given as plain fields (names, arrays), so this module needs no ROS.
"""

from __future__ import annotations

import math
import threading
from typing import Sequence

import numpy as np

from acrl_lfd.prediction.config import HordeSpec
from bento_teleop.mapping.emg_mapping import ExponentialMav


class SignalBoard:
    """Per signal: its latest raw value and when it came (message stamp, seconds)."""

    def __init__(self, spec: HordeSpec) -> None:
        self.spec = spec
        self.value = {name: math.nan for name in spec.signals}
        self.stamp = {name: -math.inf for name in spec.signals}
        self._by_topic: dict = {}
        for s in spec.signals.values():
            self._by_topic.setdefault(s.topic, []).append(s)
        self._smoothers: dict = {}  # (topic, pods, tau) -> the two pods' filter (emg_differential)
        self.rejected = 0  # messages with NaN/inf values or missing joints
        self._lock = threading.Lock()

    def topics(self) -> list:
        return sorted(self._by_topic)

    def _set(self, name: str, value: float, stamp: float) -> None:
        self.value[name] = float(value)
        self.stamp[name] = float(stamp)

    def on_joint_state(
        self,
        topic: str,
        stamp: float,
        names: Sequence[str],
        position: Sequence[float],
        velocity: Sequence[float],
    ) -> None:
        with self._lock:
            for s in self._by_topic.get(topic, ()):
                if s.kind != "joint_state":
                    continue
                values = position if s.field == "position" else velocity
                try:
                    i = list(names).index(s.joint)
                    v = float(values[i])
                except (ValueError, IndexError):
                    self.rejected += 1
                    continue
                if math.isfinite(v):
                    self._set(s.name, v, stamp)
                else:
                    self.rejected += 1

    def on_object(self, topic: str, stamp: float, object_id: int) -> None:
        with self._lock:
            for s in self._by_topic.get(topic, ()):
                if s.kind == "object":
                    self._set(s.name, float(object_id), stamp)

    def on_emg(self, topic: str, stamp: float, samples: np.ndarray) -> None:
        """``samples``: (n, pods) raw values of one or more consecutive samples."""
        samples = np.atleast_2d(np.asarray(samples, dtype=np.float64))
        with self._lock:
            if not np.isfinite(samples).all():
                self.rejected += 1
                return
            for s in self._by_topic.get(topic, ()):
                if s.kind != "emg_differential":
                    continue
                pods = [c - 1 for c in s.channels]
                if max(pods) >= samples.shape[1]:
                    self.rejected += 1
                    continue
                state = self._smoothed(topic, s.channels, s.tau, samples[:, pods])
                self._set(s.name, float(state[0] - state[1]), stamp)

    def _smoothed(self, topic: str, channels: tuple, tau: float, samples: np.ndarray) -> np.ndarray:
        """The pods' rectified, smoothed values after ``samples``: the arm's own EMG filter, started at
        the first sample's |x| (a stream has no earlier samples to average)."""
        key = (topic, channels, tau)
        smoother = self._smoothers.get(key)
        if smoother is None:
            smoother = self._smoothers[key] = ExponentialMav(samples.shape[1], tau)
            smoother.reset(np.abs(samples[0]))
            samples = samples[1:]
        if len(samples):
            smoother.filter(samples)
        return smoother.value

    def missing(self, names: Sequence[str]) -> list:
        """The signals among ``names`` that have no value yet."""
        return [n for n in names if not math.isfinite(self.value[n])]

    def normalized(self, names: Sequence[str]) -> np.ndarray:
        """The signals' latest values mapped from their ranges to [0, 1] (clamped)."""
        out = np.empty(len(names))
        for k, n in enumerate(names):
            lo, hi = self.spec.signals[n].range
            out[k] = (self.value[n] - lo) / (hi - lo)
        return np.clip(out, 0.0, 1.0)

    def raw(self, names: Sequence[str]) -> np.ndarray:
        return np.array([self.value[n] for n in names])

    def age(self, names: Sequence[str], now: float) -> dict:
        """Seconds since each signal last changed, at ``now``."""
        return {n: now - self.stamp[n] for n in names}
