"""The bento_cyberglove command loop without ROS: glove samples in, position targets out, and a watchdog.

Each glove sample yields a command unless the sample is stale (older than ``stale_timeout`` when it
arrives) or comes sooner than the command rate allows; when no fresh sample has come for the timeout,
the loop stops commanding (the arm holds its last position target) and says so in its status.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Mapping, MutableMapping, Sequence

from bento_common.diagnostics import OK, WARN, Status
from bento_common.validation import ConfigError
from bento_teleop.mapping.glove_mapping import GloveMapping

_SLOT_PARAM = re.compile(r"^ch(\d+)_(scale|offset|max_rate)$")


@dataclass
class GloveCommand:
    names: list[str]
    positions: list[float]
    stamp: float  # the glove sample's time [s]


class GloveCommandLoop:
    def __init__(self, mapping: GloveMapping) -> None:
        self.mapping = mapping
        self.samples = 0
        self.commands = 0
        self.rejected = 0
        self.stale_samples = 0
        self.stalls = 0
        self.last_error = ""
        self.last_fresh: float | None = None  # arrival time of the last fresh sample
        self._last_stamp: float | None = None
        self._next_due: float | None = None
        self._previous: float | None = None  # the last sample's stamp
        self._interval: float | None = None  # [s] the glove's sample interval (moving average)
        self.live = False

    def on_sample(self, names: Sequence[str], positions: Sequence[float], stamp: float,
                  now: float) -> GloveCommand | None:
        """The command for one glove sample, or None (stale, too soon, or rejected)."""
        self.samples += 1
        if now - stamp > self.mapping.stale_timeout:
            self.stale_samples += 1
            return None
        period = 1.0 / self.mapping.rate
        if self._previous is not None and 0.0 < stamp - self._previous < 1.0:
            delta = stamp - self._previous
            # Seeded with the command period, so one short first interval does not set the slack.
            self._interval = 0.9 * (self._interval or period) + 0.1 * delta
        self._previous = stamp
        # Due times advance by the command period on the glove's clock: a glove faster than the rate is
        # thinned evenly (100 Hz to 25 Hz is every 4th sample), and half a glove interval of slack keeps
        # the glove's jitter from skipping a sample that is due.
        slack = 0.5 * min(period, self._interval or period)
        if self._next_due is not None and stamp < self._next_due - slack:
            self.last_fresh = now
            return None
        dt = stamp - self._last_stamp if self._last_stamp is not None else 0.0
        try:
            positions = self.mapping.targets(names, positions, dt)
        except ValueError as error:
            self.rejected += 1
            self.last_error = str(error)
            return None
        self.last_fresh = now
        self._last_stamp = stamp
        self._next_due = stamp + period if self._next_due is None else self._next_due + period
        if self._next_due <= stamp - slack:  # after a pause: restart the schedule
            self._next_due = stamp + period
        self.live = True
        self.commands += 1
        return GloveCommand(self.mapping.joint_names, positions, stamp)

    def check(self, now: float) -> bool:
        """Watchdog tick: True when the glove just went stale (commands stop until it is fresh again)."""
        fresh = self.last_fresh is not None and now - self.last_fresh <= self.mapping.stale_timeout
        went_stale = self.live and not fresh
        if went_stale:
            self.stalls += 1
            self._next_due = None
        self.live = fresh
        return went_stale

    def status(self, now: float) -> Status:
        name = "bento_cyberglove: glove mapping"
        if self.live:
            status = Status(name, OK, "position control from the glove", "cyberglove")
        elif self.last_fresh is None:
            status = Status(name, WARN, f"waiting for the glove on {self.mapping.glove_topic}", "cyberglove")
        else:
            status = Status(name, WARN, f"glove stale for {now - self.last_fresh:.1f} s: not commanding",
                            "cyberglove")
        if self.rejected:
            status.add("last rejection", self.last_error)
        for key in ("samples", "commands", "rejected", "stale_samples", "stalls"):
            status.add(key, getattr(self, key))
        status.add("joints", ", ".join(self.mapping.joint_names))
        return status


def channel_slots(config_defaults: Mapping[str, Any]) -> int:
    """How many channel slots the generated dynamic_reconfigure config has (``chN_scale`` ...)."""
    slots = {int(m.group(1)) for m in (_SLOT_PARAM.match(k) for k in config_defaults) if m}
    return max(slots) + 1 if slots else 0


def reconfigure_values(mapping: GloveMapping, slots: int) -> dict[str, float]:
    values = {}
    for i, channel in enumerate(mapping.channels[:slots]):
        values[f"ch{i}_scale"] = channel.scale
        values[f"ch{i}_offset"] = channel.offset
        values[f"ch{i}_max_rate"] = channel.max_rate
    return values


def apply_reconfigure(mapping: GloveMapping, config: MutableMapping[str, Any],
                      slots: int) -> tuple[MutableMapping[str, Any], list[str]]:
    """Apply a dynamic_reconfigure request; an invalid slot keeps (and reports back) its previous values."""
    errors = []
    for i, channel in enumerate(mapping.channels[:slots]):
        keys = (f"ch{i}_scale", f"ch{i}_offset", f"ch{i}_max_rate")
        if not all(k in config for k in keys):
            continue
        try:
            mapping.set_gains(i, *(float(config[k]) for k in keys))
        except ConfigError as error:
            errors.append(f"slot {i} ({channel.joint}): {error}; kept the previous values")
        current = mapping.channels[i]
        config[keys[0]], config[keys[1]], config[keys[2]] = current.scale, current.offset, current.max_rate
    return config, errors
