"""demonstration_mapping: the record phase's glove and training-wrist IMU -> /lfd/targets and the wrist.

Subscribes  lfd.yaml's glove topic (/cyberglove/calibrated/joint_states), imu topic (/trigno/imu,
            delsys_trigno/AuxBatch in orientation mode)
Publishes   lfd.yaml's targets topic (/lfd/targets, sensor_msgs/JointState: wrist_rotation,
            wrist_flexion, hand [rad], stamped with the glove sample), /bento/joint_command (POSITION of
            the wrist rotation from the roll; bento_cyberglove drives wrist flexion and hand), /diagnostics
Parameters  ~stale_timeout [s], ~wrist_joint, ~max_rate [rad/s] (config/demonstration_mapping.yaml),
            ~arm_config (the arm configuration: the wrist's limits), ~config (YAML merged over lfd.yaml)
"""

from __future__ import annotations

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from acrl_lfd.config import load_config, package_config_path
from acrl_lfd.demonstrations.mapping import DemonstrationMapping
from acrl_lfd.runtime.live_mapping import LiveDemonstrationMapping
from bento_common.diagnostics import OK, WARN, Status, to_diagnostic_array
from bento_common.nodes.run import run_node
from bento_common.validation import ConfigError
from bento_controller.config import load_arm_config
from bento_controller.msg import JointCommand
from bento_teleop.mapping.glove_mapping import joint_limits
from delsys_trigno.msg import AuxBatch


class DemonstrationMappingNode:
    def __init__(self) -> None:
        lfd = load_config("lfd.yaml", rospy.get_param("~config", "") or None)
        settings = {k: rospy.get_param("~" + k) for k in ("stale_timeout", "wrist_joint", "max_rate")
                    if rospy.has_param("~" + k)}
        arm = load_arm_config(rospy.get_param("~arm_config", "")
                              or package_config_path("bento_controller", lfd["arm_config"]))
        wrist = settings.get("wrist_joint", "wrist_rotation")
        if wrist not in arm.names:
            raise ConfigError([f"~wrist_joint {wrist!r} is not a joint of the arm ({', '.join(arm.names)})"])
        self.core = LiveDemonstrationMapping(DemonstrationMapping(lfd["demonstration"]), settings,
                                             joint_limits(arm, wrist), rospy.get_name())
        topics = lfd["topics"]
        self.targets_pub = rospy.Publisher(topics["targets"], JointState, queue_size=10)
        self.command_pub = rospy.Publisher("/bento/joint_command", JointCommand, queue_size=10)
        self.diagnostics_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        self.published = 0
        rospy.Subscriber(topics["imu"], AuxBatch, self.on_imu, queue_size=20, tcp_nodelay=True)
        rospy.Subscriber(topics["glove"], JointState, self.on_glove, queue_size=20, tcp_nodelay=True)
        rospy.Timer(rospy.Duration(1.0), self.on_diagnostics)
        rospy.loginfo("demonstration_mapping: %s + %s (Trigno sensor %d) -> %s and %s (POSITION)",
                      topics["glove"], topics["imu"], self.core.mapping.imu_sensor, topics["targets"], wrist)

    def on_imu(self, msg: AuxBatch) -> None:
        self.core.on_imu(msg.sensor_ids, msg.channel_names, msg.samples, msg.data, msg.header.stamp.to_sec(),
                         msg.rate, rospy.get_time())

    def on_glove(self, msg: JointState) -> None:
        try:
            targets = self.core.on_glove(msg.name, msg.position, msg.header.stamp.to_sec(), rospy.get_time())
        except ValueError as error:
            rospy.logwarn_throttle(5.0, f"demonstration_mapping: glove sample refused: {error}")
            return
        if targets is None:
            rospy.logwarn_throttle(5.0, "demonstration_mapping: no fresh training-wrist orientation: "
                                        "no targets, the wrist is not commanded")
            return
        out = JointState(name=list(targets.names), position=targets.values.tolist())
        out.header.stamp = msg.header.stamp
        self.targets_pub.publish(out)
        command = JointCommand(name=[self.core.wrist_joint], mode=[JointCommand.POSITION],
                               position=[targets.wrist_command], velocity=[0.0])
        command.header.stamp = msg.header.stamp
        self.command_pub.publish(command)
        self.published += 1

    def on_diagnostics(self, _event) -> None:
        fresh = self.core.fresh(rospy.get_time())
        status = Status("demonstration_mapping: targets", OK if fresh else WARN,
                        "mapping" if fresh else "no fresh training-wrist orientation", "lfd")
        status.add("targets published", self.published).add("glove samples without orientation",
                                                            self.core.stale)
        status.add("IMU batches skipped", self.core.skipped_imu)
        self.diagnostics_pub.publish(to_diagnostic_array([status], rospy.Time.now()))


def main() -> None:
    run_node("demonstration_mapping", DemonstrationMappingNode)
