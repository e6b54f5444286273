#!/usr/bin/env python3
"""cyberglove.launch sim:=true: both joint-state topics at 25 Hz with the G_* names, stamped from the
glove clock, calibrated angles that follow the emulated hand, and diagnostics that say so. Also run
against the node reading the emulated glove directly (~rate 100, ~session of the serial source)."""

from __future__ import annotations

import unittest

import rospy
import rostest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from bento_common.waiting import Inbox
from cyberglove.joints import GLOVE_18_JOINT_NAMES


class CybergloveLaunchTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_cyberglove_launch")
        cls.raw, cls.calibrated, cls.diagnostics = Inbox(), Inbox(), Inbox()
        rospy.Subscriber("/cyberglove/raw/joint_states", JointState, cls.raw, queue_size=500)
        rospy.Subscriber("/cyberglove/calibrated/joint_states", JointState, cls.calibrated, queue_size=500)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.diagnostics, queue_size=100)
        with open(rospy.get_param("~config")) as stream:
            cls.sim = yaml.safe_load(stream)
        cls.rate = float(rospy.get_param("~rate", 25.0))
        cls.session = rospy.get_param("~session", "cyberglove-bridge v1")

    def test_both_topics_at_the_rate_with_glove_names(self) -> None:
        for inbox in (self.raw, self.calibrated):
            first = inbox.wait_count(1, "a first joint state", timeout=60)[0]
            since = inbox.mark()
            batch = inbox.wait_count(51, "51 joint states", since=since, timeout=30)
            self.assertEqual(tuple(first.name), GLOVE_18_JOINT_NAMES)
            stamps = [m.header.stamp.to_sec() for m in batch]
            self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])), "stamps must increase")
            rate = 50 / (stamps[-1] - stamps[0])
            self.assertAlmostEqual(rate, self.rate, delta=0.1 * self.rate)
            now = rospy.get_time()
            self.assertLess(abs(now - stamps[-1]), 1.0, "stamps are mapped to ROS time")

    def test_raw_and_calibrated_follow_the_emulated_hand(self) -> None:
        msgs = self.calibrated.wait_count(60, "60 calibrated joint states", timeout=60)
        raws = self.raw.wait_count(60, "60 raw joint states", timeout=60)
        index = GLOVE_18_JOINT_NAMES.index("G_IndexMPJ")
        lo, hi = self.sim["synthetic"]["finger_range"]
        values = [m.position[index] for m in msgs]
        for value in values:  # the synthetic hand keeps the fingers within finger_range
            self.assertGreaterEqual(value, lo - 0.02)
            self.assertLessEqual(value, hi + 0.02)
        self.assertGreater(max(values) - min(values), 0.05, "the hand moves")
        for msg in raws:
            self.assertTrue(all(0.0 <= v <= 1.0 for v in msg.position))

    def test_diagnostics_report_the_stream(self) -> None:
        def ok_stream(messages):
            for array in messages:
                for status in array.status:
                    if status.name.startswith("cyberglove:") and status.level == 0:
                        return status
            return None

        status = self.diagnostics.wait_for(ok_stream, "an OK cyberglove diagnostics status", timeout=60)
        values = {kv.key: kv.value for kv in status.values}
        self.assertIn(self.session, values["session"])
        self.assertEqual(values["glove"], "ok")


if __name__ == "__main__":
    rostest.rosrun("cyberglove", "cyberglove_launch", CybergloveLaunchTest)
