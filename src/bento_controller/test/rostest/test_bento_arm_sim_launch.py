#!/usr/bin/env python3
"""bento_arm.launch sim:=true: the emulator node and the driver come up together and work."""

from __future__ import annotations

import threading
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rostest_support import TIMEOUT, wait_for
from sensor_msgs.msg import JointState

from bento_controller.msg import JointCommand
from bento_controller.srv import InjectFault

NAMES = ["shoulder_rotation", "elbow_flexion", "wrist_rotation", "wrist_flexion", "hand"]


class BentoArmSimLaunchTest(unittest.TestCase):
    def setUp(self) -> None:
        rospy.init_node("test_bento_arm_sim_launch")
        self.lock = threading.Lock()
        self.state = None
        self.hand_status = None
        rospy.Subscriber("/bento/joint_states", JointState, self.on_state, queue_size=5)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics, queue_size=20)
        self.pub = rospy.Publisher("/bento/joint_command", JointCommand, queue_size=5)

    def on_state(self, msg: JointState) -> None:
        with self.lock:
            self.state = msg

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == "bento_controller: hand":
                with self.lock:
                    self.hand_status = status

    def angle(self, name: str) -> float:
        with self.lock:
            return self.state.position[self.state.name.index(name)]

    def test_arm_moves_and_reports_an_injected_alarm(self) -> None:
        self.assertTrue(wait_for(lambda: self.state is not None and self.pub.get_num_connections() > 0,
                                 "self.state is not None and self.pub.get_num_connections() > 0"))
        self.assertEqual(list(self.state.name), NAMES)
        msg = JointCommand(name=["elbow_flexion"], mode=[JointCommand.POSITION], position=[0.35])
        self.pub.publish(msg)
        self.assertTrue(wait_for(lambda: abs(self.angle("elbow_flexion") - 0.35) < 0.02,
                                 "abs(self.angle('elbow_flexion') - 0.35) < 0.02"))
        rospy.wait_for_service("/dynamixel_sim/inject_fault", timeout=TIMEOUT)
        inject = rospy.ServiceProxy("/dynamixel_sim/inject_fault", InjectFault)
        self.assertTrue(inject(fault="alarm", servo_id=5, alarm="overheat").success)
        self.assertTrue(wait_for(lambda: self.hand_status is not None
                                 and self.hand_status.level == DiagnosticStatus.ERROR
                                 and "overheating" in self.hand_status.message,
                                 "self.hand_status is not None and self.hand_status.level == Diagnost..."))


if __name__ == "__main__":
    rostest.rosrun("bento_controller", "bento_arm_sim_launch", BentoArmSimLaunchTest)
