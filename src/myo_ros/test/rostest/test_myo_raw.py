#!/usr/bin/env python3
"""myo_raw against myo_sim: topics, rates, stamps, quaternion order, arm and poses, diagnostics, vibrate."""

from __future__ import annotations

import os
import sys
import unittest

import rospy
import rostest
from std_msgs.msg import UInt8

from bento_common.waiting import Inbox, wait_for

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from myo_checks import Armband, check_emg, check_imu, values

from myo_ros.msg import MyoArm


class TestMyoRaw(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_myo_raw")
        cls.mode = rospy.get_param("~emg_mode")
        cls.myo = Armband("/")
        cls.myo.status(match=lambda s: s.message == "streaming", what="myo_raw streaming", timeout=60.0)

    def test_emg_one_message_per_sample_at_the_mode_rate(self) -> None:
        mark = self.myo.emg.mark()
        count = 400 if self.mode != "preprocessed" else 100
        messages = self.myo.emg.wait_count(count, f"{count} EMG messages", since=mark)
        check_emg(self, messages, self.mode)

    def test_imu_in_si_with_w_last(self) -> None:
        mark = self.myo.imu.mark()
        check_imu(self, self.myo.imu.wait_count(100, "100 IMU messages", since=mark))

    def test_arm_is_latched_and_poses_follow(self) -> None:
        self.myo.gest.wait_count(2, "two poses")
        late = Inbox()
        rospy.Subscriber("/myo_arm", MyoArm, late)  # subscribed after the sync event
        (arm,) = late.wait_count(1, "the latched arm")
        self.assertEqual((arm.arm, arm.xdir), (MyoArm.RIGHT, MyoArm.X_TOWARD_WRIST))
        self.assertTrue(all(0 <= g.data <= 5 or g.data == 255 for g in self.myo.gest.items()))

    def test_diagnostics_report_the_armband(self) -> None:
        mark = self.myo.diagnostics.mark()
        status = self.myo.status(mark, lambda s: "EMG rate [Hz]" in values(s), "a status with rates")
        v = values(status)
        self.assertEqual(status.level, 0, status.message)
        self.assertEqual(status.hardware_id, "FA:3A:9A:16:C4:12")
        self.assertEqual(v["firmware"], "1.5.1970.2")
        self.assertEqual(v["RSSI [dBm]"], "-57")
        self.assertEqual(v["battery [%]"], "87")
        self.assertEqual(v["EMG mode"], self.mode)
        self.assertEqual(v["lost EMG samples"], "0")

    def test_vibrate_reaches_the_armband(self) -> None:
        pub = rospy.Publisher("/myo_raw/vibrate", UInt8, queue_size=1, latch=True)
        pub.publish(UInt8(data=2))
        wait_for(lambda: rospy.get_param("/myo_sim/vibrations", []) == [2], "the armband vibrating")


if __name__ == "__main__":
    rostest.rosrun("myo_ros", "test_myo_raw", TestMyoRaw)
