#!/usr/bin/env python3
"""bento_cyberglove: the thesis's wrist flexion and hand mapping, limits, refusal of stale and bad
samples, stopping on stale input, and dynamic_reconfigure of the gains."""

from __future__ import annotations

import unittest

import rospy
import rostest
from dynamic_reconfigure.client import Client
from sensor_msgs.msg import JointState

from bento_common.waiting import Inbox
from bento_controller.msg import JointCommand

FINGERS = ("G_IndexMPJ", "G_IndexPIJ", "G_MiddleMPJ", "G_MiddlePIJ", "G_RingMPJ", "G_RingPIJ",
           "G_PinkieMPJ", "G_PinkiePIJ")


class BentoCybergloveNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_bento_cyberglove_node")
        cls.commands = Inbox()
        rospy.Subscriber("/bento/joint_command", JointCommand, cls.commands, queue_size=100)
        cls.glove = rospy.Publisher("/cyberglove/calibrated/joint_states", JointState, queue_size=10)
        cls.commands.wait_for(lambda _: cls.glove.get_num_connections() > 0, "bento_cyberglove to subscribe",
                              recheck=0.05)

    def send(self, wrist: float, fingers: float | list, age: float = 0.0, names=None) -> None:
        values = fingers if isinstance(fingers, list) else [fingers] * len(FINGERS)
        msg = JointState(name=names or ["G_WristPitch", *FINGERS], position=[wrist, *values])
        msg.header.stamp = rospy.Time.from_sec(rospy.get_time() - age)
        self.glove.publish(msg)

    def command_for(self, wrist: float, hand: float, what: str) -> JointCommand:
        """Send glove samples until a command for exactly these targets arrives (slew-limited)."""
        def match(messages):
            self.send(*self.pose)
            for m in messages:
                p = dict(zip(m.name, m.position))
                if abs(p["wrist_flexion"] - wrist) < 1e-6 and abs(p["hand"] - hand) < 1e-6:
                    return m
            return None

        return self.commands.wait_for(match, what, since=self.commands.mark(), recheck=0.04)

    def test_1_thesis_mapping_and_limits(self) -> None:
        self.pose = (0.3, 0.7)  # mean finger flexion 0.7 rad: the hand half closed
        command = self.command_for(0.3, 0.9090909 * 0.7 - 0.1363636, "the mapped command")
        self.assertEqual(list(command.mode), [JointCommand.POSITION] * 2)
        self.pose = (3.0, 2.0)  # beyond the preset's limits: clamped
        self.command_for(1.5, 1.0, "the clamped command")
        self.pose = (0.0, [0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15])  # an open hand
        self.command_for(0.0, 0.0, "the open hand")

    def test_2_stale_and_bad_samples_command_nothing(self) -> None:
        mark = self.commands.mark()
        self.send(0.8, 1.0, age=2.0)  # stale: older than stale_timeout
        self.send(0.8, [float("nan")] * 8)  # bad: NaN
        self.send(0.8, 1.0, names=["G_WristPitch"] + ["G_Other"] * 8)  # lacks the finger joints
        self.pose = (-0.2, 0.15)
        self.command_for(-0.2, 0.0, "a command for a good sample after the bad ones")
        for m in self.commands.items(mark):
            self.assertNotAlmostEqual(dict(zip(m.name, m.position))["wrist_flexion"], 0.8)

    def test_3_reconfigure_changes_the_gains(self) -> None:
        client = Client("/bento_cyberglove", timeout=30)
        client.update_configuration({"ch0_scale": 0.5, "ch0_offset": 0.1})
        self.pose = (0.4, 0.15)
        self.command_for(0.5 * 0.4 + 0.1, 0.0, "the retuned wrist mapping")
        client.update_configuration({"ch0_scale": 1.0, "ch0_offset": 0.0})
        self.command_for(0.4, 0.0, "the wrist mapping restored")


if __name__ == "__main__":
    rostest.rosrun("bento_teleop", "bento_cyberglove_node", BentoCybergloveNodeTest)
