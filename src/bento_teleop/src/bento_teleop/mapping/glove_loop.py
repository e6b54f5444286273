"""The bento_cyberglove command loop without ROS: glove samples in, position targets out.

Each glove sample yields a command unless the sample is stale (older than ``stale_timeout`` when it
arrives) or comes sooner than the command rate allows; when no fresh sample has come for the timeout,
the loop stops commanding (the arm holds its last position target) and says so in its status.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from bento_common.diagnostics import OK, WARN, Status
from bento_teleop.mapping.glove_mapping import GloveMapping
from bento_teleop.mapping.input_watch import InputWatch
from bento_teleop.mapping.reconfigure import ChannelSlots

#: bento_cyberglove's tuning: scale, offset and max_rate of each channel (cfg/BentoCyberglove.cfg).
RECONFIGURE_SLOTS = ChannelSlots((("scale", "scale"), ("offset", "offset"), ("max_rate", "max_rate")),
                                 "joint")


@dataclass
class GloveCommand:
    names: list[str]
    positions: list[float]
    stamp: float  # the glove sample's time [s]


class GloveCommandLoop(InputWatch):
    def __init__(self, mapping: GloveMapping) -> None:
        super().__init__(mapping.stale_timeout)
        self.mapping = mapping
        self.samples = 0
        self.commands = 0
        self.stale_samples = 0
        self._last_stamp: float | None = None
        self._next_due: float | None = None
        self._previous: float | None = None  # the last sample's stamp
        self._interval: float | None = None  # [s] the glove's sample interval (moving average)

    def on_sample(self, names: Sequence[str], positions: Sequence[float], stamp: float,
                  now: float) -> GloveCommand | None:
        """The command for one glove sample, or None (stale, too soon, or rejected)."""
        self.samples += 1
        if self.too_old(now - stamp):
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
            self.arrived(now)
            return None
        dt = stamp - self._last_stamp if self._last_stamp is not None else 0.0
        try:
            positions = self.mapping.targets(names, positions, dt)
        except ValueError as error:
            self.refuse(error)
            return None
        self.arrived(now)
        self._last_stamp = stamp
        self._next_due = stamp + period if self._next_due is None else self._next_due + period
        if self._next_due <= stamp - slack:  # after a pause: restart the schedule
            self._next_due = stamp + period
        self.live = True
        self.commands += 1
        return GloveCommand(self.mapping.joint_names, positions, stamp)

    def check(self, now: float) -> bool:
        """Stale-input tick: True when the glove just went stale (commands stop until it is fresh again)."""
        stalled = self.went_stale(now)
        if stalled:
            self._next_due = None
        return stalled

    def status(self, now: float) -> Status:
        name = "bento_cyberglove: glove mapping"
        if self.live:
            status = Status(name, OK, "position control from the glove", "cyberglove")
        elif self.last_arrival is None:
            status = Status(name, WARN, f"waiting for the glove on {self.mapping.glove_topic}", "cyberglove")
        else:
            status = Status(name, WARN, f"glove stale for {now - self.last_arrival:.1f} s: not commanding",
                            "cyberglove")
        if self.rejected:
            status.add("last rejection", self.last_error)
        for key in ("samples", "commands", "rejected", "stale_samples", "stalls"):
            status.add(key, getattr(self, key))
        status.add("joints", ", ".join(self.mapping.joint_names))
        return status

