"""The bento_trigno command loop without ROS: EMG batches in, bounded joint velocities out, and a watchdog.

The node feeds :class:`TrignoCommandLoop` every ``/trigno/emg`` batch and asks it for a command at a
fixed rate; this class decides whether the stream is live (else the command is zero and the filters
restart from rest), keeps the counts the diagnostics report, and applies dynamic_reconfigure updates to
the mapping so that an invalid value is refused instead of reaching the arm.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Mapping, MutableMapping, Sequence

import numpy as np

from bento_common.diagnostics import OK, WARN, Status
from bento_common.validation import ConfigError
from bento_teleop.mapping.emg_mapping import EmgMapping
from bento_teleop.mapping.emg_sources import myo_sample_as_batch

_SLOT_PARAM = re.compile(r"^ch(\d+)_(gain|threshold|max)$")


@dataclass
class Command:
    """One command cycle: velocities for the mapping's joints and what they were computed from."""

    names: list[str]
    velocities: np.ndarray
    live: bool  # False: the EMG stream is stalled (or never started) and the velocities are zero
    emg_time: float | None  # sample time of the newest EMG sample behind the command [s]


class TrignoCommandLoop:
    """EMG batches -> mapping -> commands, with the EMG watchdog and the counters for diagnostics."""

    def __init__(self, mapping: EmgMapping) -> None:
        self.mapping = mapping
        self.batches = 0
        self.samples = 0
        self.rejected = 0
        self.discontinuities = 0
        self.stalls = 0
        self.last_error = ""
        self.last_arrival: float | None = None
        self.newest_sample_time: float | None = None
        self.live = False
        self.last_command: Command | None = None
        self._next_sample: int | None = None
        self._rejected_at_last_status = 0

    def on_batch(
        self,
        data: Sequence[float] | np.ndarray,
        samples: int,
        sensor_ids: Sequence[int],
        first_sample: int,
        rate: float,
        stamp: float,
        arrival: float,
    ) -> bool:
        """Apply one EmgBatch (row-major samples x channels [V]); returns False if it was rejected.

        A rejected batch (wrong size, missing sensors, NaN) is counted and its reason kept in
        :attr:`last_error`; it neither moves the filters nor feeds the watchdog.
        """
        ids = [int(s) for s in sensor_ids]
        flat = np.asarray(data, dtype=np.float64).ravel()
        try:
            if samples <= 0 or not ids or flat.size != samples * len(ids):
                raise ValueError(
                    f"EMG batch holds {flat.size} values for {samples} samples x {len(ids)} channels"
                )
            if not rate > 0:
                raise ValueError(f"EMG batch has a non-positive rate {rate!r}")
            self.mapping.update(flat.reshape(samples, len(ids)), sensor_ids=ids)
        except ValueError as error:
            self.rejected += 1
            self.last_error = str(error)
            return False
        if self._next_sample is not None and first_sample != self._next_sample:
            self.discontinuities += 1
        self._next_sample = int(first_sample) + int(samples)
        self.batches += 1
        self.samples += int(samples)
        self.last_arrival = float(arrival)
        self.newest_sample_time = float(stamp) + (int(samples) - 1) / float(rate)
        return True

    def on_myo_sample(self, pods: Sequence[int], seq: int, stamp: float, arrival: float) -> bool:
        """Apply one Myo EMG message (8 pods, its header's sequence number); False if it was rejected."""
        try:
            data, samples, pod_ids, first = myo_sample_as_batch(pods, seq)
        except ValueError as error:
            self.rejected += 1
            self.last_error = str(error)
            return False
        return self.on_batch(data, samples, pod_ids, first, self.mapping.source.rate, stamp, arrival)

    def emg_age(self, now: float) -> float | None:
        """Seconds since the last accepted batch arrived (None before the first)."""
        return None if self.last_arrival is None else now - self.last_arrival

    def command(self, now: float) -> Command:
        """The command due at ``now``: the mapping's velocities if EMG is live, else zeros."""
        age = self.emg_age(now)
        live = age is not None and age <= self.mapping.stale_timeout
        if self.live and not live:
            self.stalls += 1
            # Restart from rest: the stale activation must not drive the arm when EMG comes back.
            self.mapping.reset()
        self.live = live
        names = self.mapping.joint_names
        if live:
            _, velocities = self.mapping.joint_velocities()
            self.last_command = Command(names, velocities, True, self.newest_sample_time)
        else:
            self.last_command = Command(names, np.zeros(len(names)), False, None)
        return self.last_command


    def status(self, now: float) -> Status:
        """The diagnostics entry at ``now``: WARN while EMG is missing or since batches were rejected."""
        age = self.emg_age(now)
        source = self.mapping.source
        if self.live:
            status = Status("bento_trigno: EMG mapping", OK, "proportional control active", source.type)
        elif age is None:
            status = Status("bento_trigno: EMG mapping", WARN, f"waiting for EMG on {source.topic}",
                            source.type)
        else:
            status = Status("bento_trigno: EMG mapping", WARN, f"no EMG for {age:.1f} s: zero velocity",
                            source.type)
        rejected = self.rejected - self._rejected_at_last_status
        if rejected:
            status.level = max(status.level, WARN)
            status.message += f"; {rejected} EMG batches rejected"
        self._rejected_at_last_status = self.rejected
        for key, value in (("batches", self.batches), ("samples", self.samples),
                           ("rejected batches", self.rejected), ("last rejection", self.last_error),
                           ("sample counter discontinuities", self.discontinuities),
                           ("watchdog trips", self.stalls),
                           ("EMG age [s]", "none yet" if age is None else f"{age:.3f}")):
            status.add(key, value)
        for name, output in zip(self.mapping.channel_names, self.mapping.outputs()):
            status.add(f"output {name}", f"{output:.3f}")
        if self.last_command is not None:
            for name, velocity in zip(self.last_command.names, self.last_command.velocities):
                status.add(f"command {name} [rad/s]", f"{velocity:.3f}")
        return status


def channel_slots(config_defaults: Mapping[str, Any]) -> int:
    """How many channel slots a generated dynamic_reconfigure config has (``chN_gain`` ... parameters)."""
    slots = {int(m.group(1)) for m in (_SLOT_PARAM.match(k) for k in config_defaults) if m}
    return max(slots) + 1 if slots else 0


def reconfigure_values(mapping: EmgMapping, slots: int) -> dict[str, float]:
    """The mapping's current channel settings as dynamic_reconfigure parameters, e.g. ``ch0_gain``."""
    values = {}
    for i, channel in enumerate(mapping.channels[:slots]):
        values[f"ch{i}_gain"] = channel.gain
        values[f"ch{i}_threshold"] = channel.threshold
        values[f"ch{i}_max"] = channel.maximum
    return values


def apply_reconfigure(
    mapping: EmgMapping, config: MutableMapping[str, Any], slots: int
) -> tuple[MutableMapping[str, Any], list[str]]:
    """Apply a dynamic_reconfigure request to the mapping's channels.

    Returns (the accepted configuration, errors). A slot whose new values are invalid (max not above
    threshold, gain <= 0) keeps its previous values, which are written back into ``config`` (updated in
    place, as the dynamic_reconfigure server expects), so rqt_reconfigure shows what is really in force.
    """
    accepted = config
    errors = []
    for i, channel in enumerate(mapping.channels[:slots]):
        keys = (f"ch{i}_gain", f"ch{i}_threshold", f"ch{i}_max")
        if not all(k in config for k in keys):
            continue
        gain, threshold, maximum = (float(config[k]) for k in keys)
        try:
            mapping.set_channel(i, gain=gain, threshold=threshold, maximum=maximum)
        except ConfigError as error:
            errors.append(f"slot {i} ({channel.name}): {error}; kept the previous values")
        current = mapping.channels[i]
        accepted[keys[0]], accepted[keys[1]], accepted[keys[2]] = (
            current.gain,
            current.threshold,
            current.maximum,
        )
    return accepted, errors
