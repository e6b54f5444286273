#!/usr/bin/env python3
"""EMG moves the arm: biceps activation flexes the emulated elbow, triceps extends it, rest holds it."""

from __future__ import annotations

import threading
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState

from delsys_trigno.srv import SetActivation

TIMEOUT = 30.0
ACTIVE = 0.2  # a mid-range proportional command with the shipped preset (see emg_to_joint_command)


def wait_for(predicate, what: str, timeout: float = TIMEOUT):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        value = predicate()
        if value:
            return value
        time.sleep(0.02)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")


class TestEmgToArm(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_emg_to_arm")
        cls.lock = threading.Lock()
        cls.state = None
        rospy.Subscriber("/bento/joint_states", JointState, cls.on_state, queue_size=5)
        rospy.wait_for_service("/trigno_sim/set_activation", timeout=60.0)
        cls.set_activation = rospy.ServiceProxy("/trigno_sim/set_activation", SetActivation)

    @classmethod
    def on_state(cls, msg: JointState) -> None:
        with cls.lock:
            cls.state = msg

    def elbow(self) -> float | None:
        with self.lock:
            state = self.state
        if state is None or "elbow_flexion" not in state.name:
            return None
        return state.position[state.name.index("elbow_flexion")]

    def activate(self, biceps: float, triceps: float) -> None:
        reply = self.set_activation(sensors=[1, 2, 3, 4], levels=[biceps, biceps, triceps, triceps])
        self.assertTrue(reply.success, reply.message)

    def test_elbow_follows_the_muscles(self):
        self.activate(0.0, 0.0)
        wait_for(lambda: self.elbow() is not None, "/bento/joint_states with the elbow")
        start = self.elbow()
        self.activate(ACTIVE, 0.0)
        wait_for(lambda: self.elbow() > start + 0.2, "the elbow to flex with the biceps")
        self.activate(0.0, 0.0)
        time.sleep(0.5)  # the command drops to zero within a frame or two; the servo settles
        held = self.elbow()
        time.sleep(1.0)
        self.assertAlmostEqual(self.elbow(), held, delta=0.02, msg="the elbow must hold at rest")
        self.activate(0.0, ACTIVE)
        wait_for(lambda: self.elbow() < held - 0.2, "the elbow to extend with the triceps")
        self.activate(0.0, 0.0)


if __name__ == "__main__":
    rostest.rosrun("bento_lfd_tests", "emg_to_arm", TestEmgToArm)
