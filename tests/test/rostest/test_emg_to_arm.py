#!/usr/bin/env python3
"""EMG moves the arm: biceps activation flexes the emulated elbow, triceps extends it, rest holds it."""

from __future__ import annotations

import os
import sys
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from emg_test_support import ACTIVE, BICEPS, ELBOW, TRICEPS, Latest, wait_for

from delsys_trigno.srv import SetActivation

HOLD, HOLD_TIME = 0.02, 1.0  # at rest the elbow stays within HOLD [rad] for HOLD_TIME [s]


class TestEmgToArm(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_emg_to_arm")
        cls.states = Latest("/bento/joint_states", JointState, keep=5)
        cls.positions: list = []  # (monotonic time, elbow position) over the last HOLD_TIME
        rospy.wait_for_service("/trigno_sim/set_activation", timeout=60.0)
        cls.set_activation = rospy.ServiceProxy("/trigno_sim/set_activation", SetActivation)

    def elbow(self) -> float | None:
        state = self.states.newest()
        if state is None or ELBOW not in state.name:
            return None
        return state.position[state.name.index(ELBOW)]

    def settled(self) -> tuple[float] | None:
        """(the elbow's position,) once it has stayed within HOLD for HOLD_TIME, polled; else None."""
        now = time.monotonic()
        position = self.elbow()
        self.positions = [(t, p) for t, p in self.positions if now - t <= HOLD_TIME] + [(now, position)]
        values = [p for _, p in self.positions]
        if now - self.positions[0][0] < 0.9 * HOLD_TIME or max(values) - min(values) > HOLD:
            return None
        return (position,)

    def activate(self, biceps: float, triceps: float) -> None:
        levels = [biceps] * len(BICEPS) + [triceps] * len(TRICEPS)
        reply = self.set_activation(sensors=list(BICEPS + TRICEPS), levels=levels)
        self.assertTrue(reply.success, reply.message)

    def test_elbow_follows_the_muscles(self):
        self.activate(0.0, 0.0)
        wait_for(lambda: self.elbow() is not None, "/bento/joint_states with the elbow")
        start = self.elbow()
        self.activate(ACTIVE, 0.0)
        wait_for(lambda: self.elbow() > start + 0.2, "the elbow to flex with the biceps")
        self.activate(0.0, 0.0)
        (held,) = wait_for(self.settled, "the elbow to come to rest and hold with the muscles relaxed")
        self.activate(0.0, ACTIVE)
        wait_for(lambda: self.elbow() < held - 0.2, "the elbow to extend with the triceps")
        self.activate(0.0, 0.0)


if __name__ == "__main__":
    rostest.rosrun("bento_lfd_tests", "emg_to_arm", TestEmgToArm)
