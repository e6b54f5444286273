"""bento_cyberglove: glove joint angles (/cyberglove/calibrated/joint_states) -> Bento joint positions.

Subscribes  the preset's glove_topic (sensor_msgs/JointState, G_* names, rad)
Publishes   /bento/joint_command (bento_controller/JointCommand, POSITION, stamped with the glove sample;
            nothing while the glove is stale), /diagnostics
Reconfigure scale/offset/max_rate per channel slot (bento_teleop/BentoCyberglove.cfg)
Parameters  ~config_file (the preset YAML), ~arm_config (the arm configuration: joint limits),
            ~diagnostics_rate [Hz]
"""

from __future__ import annotations

import threading

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from dynamic_reconfigure.server import Server
from sensor_msgs.msg import JointState

from bento_common.diagnostics import to_diagnostic_array
from bento_common.validation import ConfigError
from bento_controller.config import load_arm_config
from bento_controller.exit_status import EXIT_BAD_CONFIG
from bento_controller.msg import JointCommand
from bento_teleop.cfg import BentoCybergloveConfig
from bento_teleop.mapping.glove_loop import (
    GloveCommandLoop,
    apply_reconfigure,
    channel_slots,
    reconfigure_values,
)
from bento_teleop.mapping.glove_mapping import load_glove_mapping


class BentoCybergloveNode:
    def __init__(self) -> None:
        for name in ("~config_file", "~arm_config"):
            if not rospy.has_param(name):
                raise ConfigError([f"parameter {name} is not set"])
        self.config_file = rospy.get_param("~config_file")
        arm = load_arm_config(rospy.get_param("~arm_config"))
        self.mapping = load_glove_mapping(self.config_file, arm)
        diagnostics_rate = float(rospy.get_param("~diagnostics_rate", 1.0))
        if not diagnostics_rate > 0:
            raise ConfigError([f"parameter ~diagnostics_rate must be > 0 Hz, got {diagnostics_rate!r}"])
        self.loop = GloveCommandLoop(self.mapping)
        self.lock = threading.Lock()
        self.slots = channel_slots(BentoCybergloveConfig.defaults)
        self.command_pub = rospy.Publisher("/bento/joint_command", JointCommand, queue_size=10)
        self.diagnostics_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        for name, value in reconfigure_values(self.mapping, self.slots).items():
            rospy.set_param("~" + name, value)
        self.reconfigure = Server(BentoCybergloveConfig, self.on_reconfigure)
        self.glove_sub = rospy.Subscriber(self.mapping.glove_topic, JointState, self.on_glove, queue_size=10,
                                          tcp_nodelay=True)
        self.watchdog = rospy.Timer(rospy.Duration(self.mapping.stale_timeout / 4.0), self.on_watchdog)
        self.diagnostics_timer = rospy.Timer(rospy.Duration(1.0 / diagnostics_rate), self.on_diagnostics)
        rospy.loginfo("bento_cyberglove: %s -> %s (POSITION) at up to %.0f Hz, watchdog %.2f s (preset %s)",
                      self.mapping.glove_topic, ", ".join(self.mapping.joint_names), self.mapping.rate,
                      self.mapping.stale_timeout, self.config_file)

    def on_glove(self, msg: JointState) -> None:
        with self.lock:
            was_live = self.loop.live
            command = self.loop.on_sample(msg.name, msg.position, msg.header.stamp.to_sec(), rospy.get_time())
            error, rejected = self.loop.last_error, self.loop.rejected
        if command is None:
            if error and rejected:
                rospy.logwarn_throttle(5.0, f"bento_cyberglove: glove sample refused: {error}")
            return
        if not was_live:
            rospy.loginfo("bento_cyberglove: the glove is fresh: position control active")
        out = JointCommand(name=command.names, mode=[JointCommand.POSITION] * len(command.names),
                           position=command.positions, velocity=[0.0] * len(command.names))
        out.header.stamp = rospy.Time.from_sec(command.stamp)
        self.command_pub.publish(out)

    def on_watchdog(self, _event) -> None:
        with self.lock:
            went_stale = self.loop.check(rospy.get_time())
        if went_stale:
            rospy.logwarn("bento_cyberglove: no fresh glove sample for %.2f s: not commanding "
                          "(the arm holds)", self.mapping.stale_timeout)

    def on_reconfigure(self, config, _level):
        with self.lock:
            config, errors = apply_reconfigure(self.mapping, config, self.slots)
        for error in errors:
            rospy.logwarn("bento_cyberglove: reconfigure refused: %s", error)
        return config

    def on_diagnostics(self, _event) -> None:
        with self.lock:
            status = self.loop.status(rospy.get_time())
        self.diagnostics_pub.publish(to_diagnostic_array([status], rospy.Time.now()))


def main() -> None:
    rospy.init_node("bento_cyberglove")
    try:
        BentoCybergloveNode()
    except ConfigError as error:
        rospy.logfatal("bento_cyberglove: %s", error)
        raise SystemExit(EXIT_BAD_CONFIG) from None
    rospy.spin()
