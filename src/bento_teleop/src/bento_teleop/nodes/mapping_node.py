"""What both teleoperation nodes wire the same way: their parameters, online tuning and diagnostics.

A mapping node reads its preset at start-up (a bad one refuses the start, with every problem listed),
is tuned online through dynamic_reconfigure channel slots that start from the preset, and reports its
command loop's status on /diagnostics. The loop is shared between ROS callbacks under one lock.
"""

from __future__ import annotations

import threading
from typing import Any

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from dynamic_reconfigure.server import Server

from bento_common.diagnostics import to_diagnostic_array
from bento_common.validation import ConfigError
from bento_teleop.mapping.reconfigure import ChannelSlots


def required_param(name: str, what: str) -> Any:
    """A private parameter the node cannot start without (``what`` says what it is for)."""
    if not rospy.has_param(name):
        raise ConfigError([f"parameter {name} ({what}) is not set"])
    return rospy.get_param(name)


class MappingNode:
    """The shared wiring; a subclass builds ``self.mapping`` and ``self.loop``, then starts the rest."""

    name = ""
    mapping: Any
    loop: Any

    def __init__(self) -> None:
        self.config_file = required_param("~config_file", f"the {self.name} preset YAML")
        self.diagnostics_rate = float(rospy.get_param("~diagnostics_rate", 1.0))
        if not self.diagnostics_rate > 0:
            raise ConfigError([f"parameter ~diagnostics_rate must be > 0 Hz, got {self.diagnostics_rate!r}"])
        self.lock = threading.Lock()
        self.diagnostics_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)

    def start_tuning(self, config_type: Any, slots: ChannelSlots) -> None:
        """Serve the channel slots; the preset, not a value an earlier run left, gives the start values."""
        self.slots = slots
        self.slot_count = slots.count(config_type.defaults)
        if len(self.mapping.channels) > self.slot_count:
            rospy.logwarn("%s: only the first %d channels are tunable online", self.name, self.slot_count)
        # Seed the parameters before the server reads them, so values left on the parameter server by an
        # earlier run do not win over the YAML.
        for name, value in slots.values(self.mapping, self.slot_count).items():
            rospy.set_param("~" + name, value)
        self.reconfigure = Server(config_type, self.on_reconfigure)

    def start_diagnostics(self) -> None:
        self.diagnostics_timer = rospy.Timer(rospy.Duration(1.0 / self.diagnostics_rate), self.on_diagnostics)

    def on_reconfigure(self, config, _level):
        with self.lock:
            config, errors = self.slots.apply(self.mapping, config, self.slot_count)
        for error in errors:
            rospy.logwarn("%s: reconfigure refused: %s", self.name, error)
        return config

    def on_diagnostics(self, _event: rospy.timer.TimerEvent) -> None:
        with self.lock:
            status = self.loop.status(rospy.get_time())
        self.diagnostics_pub.publish(to_diagnostic_array([status], rospy.Time.now()))
