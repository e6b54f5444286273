#!/usr/bin/env python3
"""The glove moves the arm: the emulated hand's wrist pitch and finger flexion become the emulated Bento
Arm's wrist_flexion and hand through the whole glove path; server loss stops the commands and the
arm holds; the returned server resumes them."""

from __future__ import annotations

import signal
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState

from bento_common.waiting import Inbox, wait_for
from bento_controller.msg import JointCommand
from cyberglove.bridge.server_process import ServerProcess

FINGERS = ("G_IndexMPJ", "G_IndexPIJ", "G_MiddleMPJ", "G_MiddlePIJ", "G_RingMPJ", "G_RingPIJ",
           "G_PinkieMPJ", "G_PinkiePIJ")
TOLERANCE = 0.03  # [rad] one glove sensor count is 0.01 rad, the servo's resolution 0.0015 rad


def hand_pose(wrist_pitch: float, finger_flexion: float) -> JointState:
    names = ["G_WristPitch", *FINGERS]
    return JointState(name=names, position=[wrist_pitch] + [finger_flexion] * len(FINGERS))


class GloveToArmTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_glove_to_arm")
        cls.commands, cls.states = Inbox(), Inbox()
        rospy.Subscriber("/bento/joint_command", JointCommand, cls.commands, queue_size=500)
        rospy.Subscriber("/bento/joint_states", JointState, cls.states, queue_size=50)
        cls.hand = rospy.Publisher("/glove_sim/hand", JointState, queue_size=5, latch=True)
        cls.server = ServerProcess(rospy.get_param("~link"), rospy.get_param("~calibration"),
                                   rospy.get_param("~port_file"))

    @classmethod
    def tearDownClass(cls) -> None:
        cls.stop_server(signal.SIGTERM)

    @classmethod
    def start_server(cls) -> None:
        cls.server.start()

    @classmethod
    def stop_server(cls, how: int) -> None:
        cls.server.stop(how)

    def arm_at(self, wrist: float, hand: float, what: str) -> None:
        def there(states):
            if not states:
                return None
            state = states[-1]
            position = dict(zip(state.name, state.position))
            return (abs(position["wrist_flexion"] - wrist) < TOLERANCE
                    and abs(position["hand"] - hand) < TOLERANCE)

        self.states.wait_for(there, what, timeout=60)

    def test_the_arm_follows_the_glove_through_server_loss_and_return(self) -> None:
        self.start_server()
        # Open hand, wrist extended: hand_open (0.0) and wrist_flexion = G_WristPitch.
        self.hand.publish(hand_pose(-0.4, 0.15))
        self.arm_at(-0.4, 0.0, "the arm at the open hand, wrist extended")
        command = self.commands.latest()
        self.assertEqual(list(command.mode), [JointCommand.POSITION] * 2)
        self.assertEqual(list(command.name), ["wrist_flexion", "hand"])

        # A fist with the wrist flexed: hand_closed (1.0).
        self.hand.publish(hand_pose(0.5, 1.25))
        self.arm_at(0.5, 1.0, "the arm at the fist, wrist flexed")

        # Server loss: the glove path goes quiet, bento_cyberglove stops commanding, the arm holds.
        mark = self.commands.mark()
        self.stop_server(signal.SIGKILL)
        lost = rospy.get_time()
        # A new pose while the server is away must not reach the arm...
        self.hand.publish(hand_pose(0.0, 0.6))
        self.arm_at(0.5, 1.0, "the arm holding while the server is away")
        returned = rospy.get_time()
        self.start_server()
        # ... until the server is back: then the arm goes there.
        expected_hand = 0.9090909 * 0.6 - 0.1363636
        self.arm_at(0.0, expected_hand, "the arm following the glove after the server returned")
        during = [c for c in self.commands.items(mark) if lost + 0.1 < c.header.stamp.to_sec() < returned]
        self.assertEqual(during, [], "no command while the server was away")
        wait_for(lambda: self.server.process.poll() is None, "the server still running")


if __name__ == "__main__":
    rostest.rosrun("bento_lfd_tests", "glove_to_arm", GloveToArmTest)
