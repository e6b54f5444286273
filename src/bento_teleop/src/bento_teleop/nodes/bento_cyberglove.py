"""bento_cyberglove: glove joint angles (/cyberglove/calibrated/joint_states) -> Bento joint positions.

Subscribes  the preset's glove_topic (sensor_msgs/JointState, G_* names, rad)
Publishes   /bento/joint_command (bento_controller/JointCommand, POSITION, stamped with the glove sample;
            nothing while the glove is stale), /diagnostics
Reconfigure scale/offset/max_rate per channel slot (bento_teleop/BentoCyberglove.cfg)
Parameters  ~config_file (the preset YAML), ~arm_config (the arm configuration: joint limits),
            ~diagnostics_rate [Hz]
"""

from __future__ import annotations

import rospy
from sensor_msgs.msg import JointState

from bento_common.nodes.run import run_node
from bento_controller.config import load_arm_config
from bento_controller.msg import JointCommand
from bento_teleop.cfg import BentoCybergloveConfig
from bento_teleop.mapping.glove_loop import RECONFIGURE_SLOTS, GloveCommandLoop
from bento_teleop.mapping.glove_mapping import load_glove_mapping
from bento_teleop.nodes.mapping_node import MappingNode, required_param


class BentoCybergloveNode(MappingNode):
    name = "bento_cyberglove"

    def __init__(self) -> None:
        super().__init__()
        arm = load_arm_config(required_param("~arm_config", "the arm configuration: joint limits"))
        self.mapping = load_glove_mapping(self.config_file, arm)
        self.loop = GloveCommandLoop(self.mapping)
        self.command_pub = rospy.Publisher("/bento/joint_command", JointCommand, queue_size=10)
        self.start_tuning(BentoCybergloveConfig, RECONFIGURE_SLOTS)
        self.glove_sub = rospy.Subscriber(self.mapping.glove_topic, JointState, self.on_glove, queue_size=10,
                                          tcp_nodelay=True)
        self.stale_timer = rospy.Timer(rospy.Duration(self.mapping.stale_timeout / 4.0), self.on_stale_tick)
        self.start_diagnostics()
        rospy.loginfo("bento_cyberglove: %s -> %s (POSITION) at up to %.0f Hz, stale after %.2f s "
                      "(preset %s)", self.mapping.glove_topic, ", ".join(self.mapping.joint_names),
                      self.mapping.rate, self.mapping.stale_timeout, self.config_file)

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

    def on_stale_tick(self, _event) -> None:
        with self.lock:
            went_stale = self.loop.check(rospy.get_time())
        if went_stale:
            rospy.logwarn("bento_cyberglove: no fresh glove sample for %.2f s: not commanding "
                          "(the arm holds)", self.mapping.stale_timeout)


def main() -> None:
    run_node("bento_cyberglove", BentoCybergloveNode)
