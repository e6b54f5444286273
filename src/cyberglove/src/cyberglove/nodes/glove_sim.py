"""glove_sim: an emulated CyberTouch II on a pseudo-terminal, for the cyberglove_server or node.

Parameters  ~sensors (18|22), ~source (synthetic|file|held), ~file (CSV for source file),
            ~synthetic (SyntheticHand settings), ~sensor_ranges ({G_*: [lo, hi] rad}),
            ~link (symlink to the pty [default: $ROS_HOME/ttyCYBERGLOVE_SIM]), ~faults (at start-up)
Sets        ~port_path: the pty path
Subscribes  ~hand (sensor_msgs/JointState): the held hand's angles [rad] (source held)
Services    ~inject_fault (cyberglove/InjectFault)
"""

from __future__ import annotations

import os

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from bento_common.diagnostics import OK, WARN, Status, to_diagnostic_array
from bento_common.nodes.run import run_node
from cyberglove.emulator.glove_sim import GloveSim, hand_from
from cyberglove.emulator.hand import HeldHand
from cyberglove.joints import joint_names
from cyberglove.srv import InjectFault, InjectFaultResponse


def default_link() -> str:
    ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return os.path.join(ros_home, "ttyCYBERGLOVE_SIM")


class GloveSimNode:
    def __init__(self) -> None:
        sensors = int(rospy.get_param("~sensors", 18))
        names = joint_names(sensors)
        hand = hand_from(rospy.get_param("~source", "synthetic"), names, rospy.get_param("~file", ""),
                         rospy.get_param("~synthetic", {}))
        self.sim = GloveSim(sensors, hand, rospy.get_param("~sensor_ranges", {}),
                            link=rospy.get_param("~link", default_link()))
        self.sim.start()
        rospy.set_param("~port_path", self.sim.port)
        for fault in rospy.get_param("~faults", []):
            self.sim.inject(str(fault))
        self.diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        rospy.Subscriber("~hand", JointState, self.on_hand, queue_size=10)
        rospy.Service("~inject_fault", InjectFault, self.on_inject)
        rospy.Timer(rospy.Duration(1.0), lambda _: self.publish_diagnostics())
        rospy.on_shutdown(self.sim.close)
        rospy.loginfo("glove_sim: %d-sensor glove on %s%s, hand %s", sensors, self.sim.port,
                      f" ({self.sim.link})" if self.sim.link else "", type(hand).__name__)

    def on_hand(self, msg: JointState) -> None:
        if not isinstance(self.sim.hand, HeldHand):
            rospy.logwarn_throttle(10.0, "glove_sim: ~hand is used only with source 'held'")
            return
        try:
            self.sim.hand.set(dict(zip(msg.name, msg.position)))
        except ValueError as error:
            rospy.logwarn("glove_sim: ~hand: %s", error)

    def on_inject(self, req) -> InjectFaultResponse:
        try:
            self.sim.inject(req.fault, req.count)
        except ValueError as error:
            return InjectFaultResponse(success=False, message=str(error))
        rospy.logwarn("glove_sim: fault %s (count %d)", req.fault, req.count)
        return InjectFaultResponse(success=True, message=f"fault {req.fault}")

    def publish_diagnostics(self) -> None:
        status = Status("glove_sim: emulated glove", OK, "emulating", self.sim.link or self.sim.port)
        if self.sim.fault != "none":
            status.escalate(WARN, f"fault injected: {self.sim.fault}")
        status.add("streaming", self.sim.streaming).add("period [s]", self.sim.period)
        for key, value in self.sim.counts.items():
            status.add(key, value)
        self.diag_pub.publish(to_diagnostic_array([status], rospy.Time.now()))


def main() -> None:
    run_node("glove_sim", GloveSimNode, errors=(ValueError,), startup_errors=(OSError,))
