#!/usr/bin/env python3
"""gvf.launch sim:=true: the session bag through camera_sim, vision_features and the gvf node."""

from __future__ import annotations

import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import JointState

from acrl_lfd.msg import GvfPredictions, VisionObject
from acrl_lfd.prediction.returns import discounted_return
from bento_common.waiting import Inbox

TARGETS = ["wrist_rotation", "wrist_flexion", "hand"]
LISTEN = 60.0  # seconds of the recording's clock
# Offline (python -m acrl_lfd.cli.predict --load-weights) the held-out session gives NRMSE 0.22-0.29 per
# window with the vision input and 0.64-1.05 without; a loaded machine drops some of the node's updates,
# hence the margin.
NRMSE_BOUND = 0.45


class TestGvfLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("gvf_launch_test")
        cls.predictions, cls.targets = Inbox(), Inbox()
        cls.live, cls.recorded = Inbox(), Inbox()
        rospy.Subscriber("/gvf/predictions", GvfPredictions, cls.predictions, queue_size=1000)
        rospy.Subscriber("/lfd/targets", JointState, cls.targets, queue_size=1000)
        rospy.Subscriber("/vision/object", VisionObject, cls.live, queue_size=100)
        rospy.Subscriber("/recorded/vision/object", VisionObject, cls.recorded, queue_size=100)
        first = cls.predictions.wait_count(1, "the first prediction", 120.0)[0]
        cls.start = first.header.stamp.to_sec()
        cls.predictions.wait_for(
            lambda m: m and m[-1].header.stamp.to_sec() > cls.start + LISTEN,
            f"{LISTEN:.0f} s of predictions",
            LISTEN * 4 + 60.0,
        )

    def test_predictions_carry_every_gvf_with_its_discount(self) -> None:
        msg = self.predictions.items()[-1]
        self.assertEqual(list(msg.name), [*TARGETS, *(f"{n}/no_object" for n in TARGETS)])
        self.assertEqual(list(msg.cumulant), [f"{n}_target" for n in TARGETS] * 2)
        np.testing.assert_allclose(msg.gamma, 0.99)
        np.testing.assert_allclose(msg.timescale, 1.0)
        np.testing.assert_allclose(msg.normalized, np.array(msg.prediction) * 0.01, rtol=1e-9)

    def test_the_updates_follow_the_recording_clock_at_the_fixed_period(self) -> None:
        stamps = np.array([m.header.stamp.to_sec() for m in self.predictions.items()])
        steps = np.diff(stamps)
        self.assertTrue((steps > 0).all())
        self.assertAlmostEqual(float(np.median(steps)), 0.01, delta=0.002)

    def test_live_frames_are_classified_as_in_the_recording(self) -> None:
        recorded = {m.header.stamp.to_nsec(): m.object for m in self.recorded.items()}
        matched = [
            (m.object, recorded[m.header.stamp.to_nsec()])
            for m in self.live.items()
            if m.header.stamp.to_nsec() in recorded
        ]
        self.assertGreater(len(matched), 100)
        self.assertEqual([pair for pair in matched if pair[0] != pair[1]], [])
        self.assertEqual({live for live, _ in matched}, {"none", "blue_ball", "red_sponge", "yellow_ball"})

    def test_learned_predictions_follow_the_true_return_of_the_held_out_session(self) -> None:
        preds = self.predictions.items()
        t = np.array([m.header.stamp.to_sec() for m in preds])
        p = np.array([m.normalized for m in preds])
        targets = self.targets.items()
        tt = np.array([m.header.stamp.to_sec() for m in targets])
        order = np.argsort(tt)
        tv = np.array([[m.position[list(m.name).index(j)] for j in TARGETS] for m in targets])[order]
        grid = np.arange(t[0], min(t[-1], tt[order][-1]), 0.01)
        cumulants = tv[np.clip(np.searchsorted(tt[order], grid, side="right") - 1, 0, len(tv) - 1)]
        truth = np.tile(discounted_return(cumulants, np.full(3, 0.99)) * 0.01, 2)  # with and without vision
        scored = grid < grid[-1] - 5.0  # the last 5 s lack their future
        at = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, len(t) - 1)
        error = p[at][scored] - truth[scored]
        nrmse = np.sqrt((error**2).mean(axis=0)) / truth[scored].std(axis=0)
        rospy.loginfo(
            "gvf_launch_test: NRMSE over %.0f s of the held-out session, with vision %s, without %s",
            grid[-1] - grid[0], nrmse[:3].round(3), nrmse[3:].round(3),
        )
        self.assertTrue((nrmse[:3] < NRMSE_BOUND).all(), f"NRMSE {nrmse[:3]} not all under {NRMSE_BOUND}")
        # Wrist rotation differs most between the objects: the camera is what predicts it.
        self.assertLess(nrmse[0], 0.85 * nrmse[3])

if __name__ == "__main__":
    rostest.rosrun("acrl_lfd", "gvf_launch_test", TestGvfLaunch)
