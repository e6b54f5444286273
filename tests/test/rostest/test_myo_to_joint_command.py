#!/usr/bin/env python3
"""The elbow from Myo EMG end to end: the emulated armband's biceps and triceps bursts move the command.

myo_sim (BGAPI on a pseudo-terminal) -> myo_raw -> /myo_emg -> bento_trigno -> /bento/joint_command.
The emulated forearm contracts the biceps (pod 3) and then the triceps (pod 8) every 4 s, so the
elbow command must go positive, then negative, then positive again.
"""

from __future__ import annotations

import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray

from bento_common.waiting import Inbox
from bento_controller.msg import JointCommand

ELBOW = "elbow_flexion"
MOVING = 0.3  # [rad/s] clearly driven, far above rest (zero: below threshold)
TIMEOUT = 60.0


class TestMyoToJointCommand(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_myo_to_joint_command")
        cls.commands = Inbox()
        cls.diagnostics = Inbox()
        rospy.Subscriber("/bento/joint_command", JointCommand, cls.commands, queue_size=100)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.diagnostics, queue_size=50)

    def elbow(self, predicate, what: str, since: int) -> int:
        def matches(message) -> bool:
            return (list(message.name) == [ELBOW] and message.mode[0] == JointCommand.VELOCITY
                    and predicate(message.velocity[0]))

        self.commands.wait_message(matches, what, TIMEOUT, since)
        return self.commands.mark()

    def test_biceps_then_triceps_flex_then_extend_the_elbow(self) -> None:
        mark = self.elbow(lambda v: v > MOVING, "the biceps flexing the elbow", 0)
        mark = self.elbow(lambda v: v < -MOVING, "the triceps extending the elbow", mark)
        self.elbow(lambda v: v > MOVING, "the biceps flexing it again", mark)
        velocities = [m.velocity[0] for m in self.commands.items() if list(m.name) == [ELBOW]]
        self.assertLessEqual(max(abs(v) for v in velocities), 1.79)  # the joint's bound

    def test_the_mapping_reports_the_myo_as_its_source(self) -> None:
        def live_mapping(arrays):
            for array in arrays:
                for status in array.status:
                    if status.name == "bento_trigno: EMG mapping" and status.level == 0:
                        return status
            return None

        status = self.diagnostics.wait_for(live_mapping, "bento_trigno live on Myo EMG", TIMEOUT)
        self.assertEqual(status.hardware_id, "myo")
        values = {kv.key: kv.value for kv in status.values}
        self.assertEqual(values["sample counter discontinuities"], "0")
        self.assertEqual(values["rejected batches"], "0")


if __name__ == "__main__":
    rostest.rosrun("bento_lfd_tests", "test_myo_to_joint_command", TestMyoToJointCommand)
