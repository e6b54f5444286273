#!/usr/bin/env python3
"""learn.launch mode:=online sim:=true, a short run: a stretch of the training session's EMG and targets
played twice in real time, acrl_policy learning on the emulated arm at 25 Hz, its error lower on the second
pass than on the first, its policy saved when the launch is stopped."""

from __future__ import annotations

import os
import sys
import unittest

import numpy as np
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_support import JOINTS, Arm, begin, fixture, roslaunch, sim_link, step_rate

from acrl_lfd.agent.policy import Policy
from acrl_lfd.msg import EmgFeatures
from bento_common.waiting import Inbox, wait_for

SECONDS = 60.0  # of demo_train.bag, played twice
SKIP = 50  # updates at the start of each pass left out of the comparison (the first pass's start-up)
# The learners start from demo_policy_early.npz, 1.5 simulated minutes into learning, where (offline, four
# seeds) the error still falls by 10-20 % per half minute: a minute online must show the same. Passes of
# 15 s were too short: the second pass's error was 0.95 of the first's with a spread of 0.08, so one run
# in eight failed under load; passes of 60 s halve it.


class TestLearnOnline(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        cls.start_policy, out = begin("test_learn_online", "demo_policy_early.npz")
        cls.saved = os.path.join(out, "online.npz")
        arm = Arm()
        cls.features = Inbox()
        rospy.Subscriber("/lfd/emg_features", EmgFeatures, cls.features, queue_size=1000)
        launch = roslaunch("learn.launch", mode="online", sim="true", bag=fixture("demo_train.bag"),
                        duration=SECONDS, loop="true", policy=cls.start_policy, save_to=cls.saved,
                        save_period=60, sim_link=sim_link("learn_online"), seed=1)
        try:
            for joint in JOINTS:
                arm.steps[joint].wait_count(int(2 * SECONDS * 25), f"two passes of {joint}'s steps",
                                            SECONDS * 8 + 90.0)
            # Ctrl-C, as a user ends a looped run: the learner saves on the way out
            launch.stop()
            wait_for(lambda: launch.process.poll() is not None, "learn.launch to end", 30.0)
        finally:
            arm.close()
            cls.code = launch.stop()
            cls.output = launch.output()
        cls.steps = {j: arm.steps[j].items() for j in JOINTS}

    def test_every_joint_steps_at_25_hz_while_the_session_plays(self) -> None:
        for joint in JOINTS:
            steps = self.steps[joint]
            self.assertGreaterEqual(len(steps), SECONDS * 25 * 2, joint)
            self.assertAlmostEqual(step_rate(steps), 25.0, delta=2.5, msg=joint)  # as in test_deploy_launch
            self.assertTrue(all(m.joint == joint and len(m.state) == 4 for m in steps))
            self.assertTrue(any(m.td_error != 0.0 for m in steps), f"{joint} never learned")

    def test_the_processed_emg_the_learners_see_is_published(self) -> None:
        features = self.features.items()
        self.assertGreater(len(features), SECONDS * 25)  # Trigno batches come faster than the updates
        self.assertEqual(list(features[-1].name), ["biceps_mav", "triceps_mav", "biceps_minus_triceps"])
        values = np.array([m.value for m in features])
        normalized = np.array([m.normalized for m in features])
        np.testing.assert_allclose(values[:, 0] - values[:, 1], values[:, 2], rtol=1e-9, atol=1e-15)
        self.assertTrue((values[:, :2] >= 0).all() and ((normalized >= 0) & (normalized <= 1)).all())
        self.assertGreater(np.ptp(normalized[:, 2]), 0.2)  # the session's contractions, not a constant
        # the state every learner update stepped from holds a published normalized differential. Strong
        # contractions clip it at 0 or 1 for a while, and two updates between the same EMG batches see one
        # value, so how many distinct values the updates saw depends on timing: the check is per update.
        published = {round(v, 9) for v in normalized[:, 2]}
        states = [round(m.state[0], 9) for m in self.steps[JOINTS[0]]]
        seen = sum(state in published for state in states)
        self.assertGreaterEqual(seen, 0.95 * len(states), f"{seen} of {len(states)} updates")
        self.assertGreater(len(set(states)), SECONDS * 10)  # it follows the contractions, not one value

    def test_the_error_falls_from_the_first_pass_to_the_second(self) -> None:
        per_pass = int(SECONDS * 25)
        errors = np.array([[abs(m.target - m.angle) for m in self.steps[j][:2 * per_pass]] for j in JOINTS])
        summed = errors.sum(axis=0)
        first, second = summed[SKIP:per_pass].mean(), summed[per_pass + SKIP:].mean()
        rospy.loginfo("summed error over the joints: first pass %.4f, second pass %.4f", first, second)
        self.assertLess(second, first)

    def test_the_policy_is_saved_as_train_saves_it(self) -> None:
        self.assertIn("policy saved to", self.output)
        saved = Policy.load(self.saved)
        start = Policy.load(self.start_policy)
        self.assertEqual(saved.metadata["preset"], "study1")
        self.assertGreaterEqual(saved.metadata["online_updates"], SECONDS * 25 * 2)
        self.assertGreater(saved.metadata["simulated_minutes"], start.metadata["simulated_minutes"])
        changed = saved.learners.state_dict()["u_mu"] - start.learners.state_dict()["u_mu"]
        self.assertTrue((np.abs(changed).sum(axis=1) > 0).all())


if __name__ == "__main__":
    rostest.rosrun("acrl_lfd", "learn_online", TestLearnOnline)
