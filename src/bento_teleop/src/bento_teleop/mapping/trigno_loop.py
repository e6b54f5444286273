"""The bento_trigno command loop without ROS: EMG batches in, bounded joint velocities out.

The node feeds :class:`TrignoCommandLoop` every ``/trigno/emg`` batch and asks it for a command at a
fixed rate; this class decides whether the stream is live (else the command is zero and the filters
restart from rest) and keeps the counts the diagnostics report. :data:`RECONFIGURE_SLOTS` applies
dynamic_reconfigure updates to the mapping so that an invalid value is refused instead of reaching the arm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from bento_common.diagnostics import OK, WARN, Status
from bento_teleop.mapping.emg_mapping import EmgMapping
from bento_teleop.mapping.emg_sources import myo_sample_as_batch
from bento_teleop.mapping.input_watch import InputWatch
from bento_teleop.mapping.reconfigure import ChannelSlots

#: bento_trigno's tuning: gain, threshold and max of each channel (cfg/BentoTrigno.cfg).
RECONFIGURE_SLOTS = ChannelSlots((("gain", "gain"), ("threshold", "threshold"), ("max", "maximum")), "name")


@dataclass
class Command:
    """One command cycle: velocities for the mapping's joints and what they were computed from."""

    names: list[str]
    velocities: np.ndarray
    live: bool  # False: the EMG stream is stalled (or never started) and the velocities are zero
    emg_time: float | None  # sample time of the newest EMG sample behind the command [s]


class TrignoCommandLoop(InputWatch):
    """EMG batches -> mapping -> commands, zero while the EMG is stale, and the counters for diagnostics."""

    def __init__(self, mapping: EmgMapping) -> None:
        super().__init__(mapping.stale_timeout)
        self.mapping = mapping
        self.batches = 0
        self.samples = 0
        self.discontinuities = 0
        self.newest_sample_time: float | None = None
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
        :attr:`last_error`; it neither moves the filters nor counts as fresh input.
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
            self.refuse(error)
            return False
        if self._next_sample is not None and first_sample != self._next_sample:
            self.discontinuities += 1
        self._next_sample = int(first_sample) + int(samples)
        self.batches += 1
        self.samples += int(samples)
        self.arrived(arrival)
        self.newest_sample_time = float(stamp) + (int(samples) - 1) / float(rate)
        return True

    def on_myo_sample(self, pods: Sequence[int], seq: int, stamp: float, arrival: float) -> bool:
        """Apply one Myo EMG message (8 pods, its header's sequence number); False if it was rejected."""
        try:
            data, samples, pod_ids, first = myo_sample_as_batch(pods, seq)
        except ValueError as error:
            self.refuse(error)
            return False
        return self.on_batch(data, samples, pod_ids, first, self.mapping.source.rate, stamp, arrival)

    def command(self, now: float) -> Command:
        """The command due at ``now``: the mapping's velocities if EMG is live, else zeros."""
        if self.went_stale(now):
            # Restart from rest: the stale activation must not drive the arm when EMG comes back.
            self.mapping.reset()
        names = self.mapping.joint_names
        if self.live:
            _, velocities = self.mapping.joint_velocities()
            self.last_command = Command(names, velocities, True, self.newest_sample_time)
        else:
            self.last_command = Command(names, np.zeros(len(names)), False, None)
        return self.last_command

    def status(self, now: float) -> Status:
        """The diagnostics entry at ``now``: WARN while EMG is missing or since batches were rejected."""
        age = self.age(now)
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

