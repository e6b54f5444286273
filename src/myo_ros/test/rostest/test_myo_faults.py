#!/usr/bin/env python3
"""myo_raw through myo_sim's faults: a dropped link, garbage, a 6-byte classifier, a silent dongle,
an impossible IMU orientation."""

from __future__ import annotations

import os
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from myo_checks import Armband, values

from myo_ros.srv import InjectFault


def streaming(status) -> bool:
    return status.level == 0 and status.message == "streaming"


class TestMyoFaults(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_myo_faults")
        cls.myo = Armband("/")
        rospy.wait_for_service("/myo_sim/inject_fault", timeout=60.0)
        cls.inject = rospy.ServiceProxy("/myo_sim/inject_fault", InjectFault)
        cls.myo.status(match=streaming, what="myo_raw streaming", timeout=60.0)

    def fault(self, name: str, value: float = 0.0) -> None:
        reply = self.inject(name, value)
        self.assertTrue(reply.success, reply.message)

    def test_1_a_dropped_link_is_reconnected(self) -> None:
        before = int(values(self.myo.status(match=streaming))["connections"])
        mark = self.myo.diagnostics.mark()
        self.fault("disconnect")
        self.myo.status(mark, lambda s: s.level == 2 and "dropped" in s.message, "the drop reported")
        self.myo.status(mark, lambda s: streaming(s) and int(values(s)["connections"]) == before + 1,
                        "streaming on a new connection")
        emg = self.myo.emg.mark()
        self.myo.emg.wait_count(200, "EMG after reconnecting", since=emg)

    def test_2_garbage_is_skipped_and_streaming_goes_on(self) -> None:
        mark = self.myo.diagnostics.mark()
        self.fault("garbage", 64)
        self.fault("garbage_rate", 0.05)
        emg = self.myo.emg.mark()
        messages = self.myo.emg.wait_count(400, "EMG through the garbage", since=emg)
        self.fault("garbage_rate", 0.0)
        status = self.myo.status(mark, lambda s: int(values(s).get("skipped bytes", 0)) > 0,
                                 "the skipped bytes counted")
        # Garbage may hide a notification (a warning, counted as lost) but never breaks the stream.
        self.assertLess(status.level, 2, status.message)
        stamps = [m.header.stamp.to_sec() for m in messages]
        self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])))
        self.assertTrue(all(len(m.data) == 8 for m in messages))

    def test_3_a_six_byte_classifier_payload_is_a_pose(self) -> None:
        mark = self.myo.gest.mark()
        self.fault("classifier", 4)  # the sim sends 3-byte payloads otherwise
        self.myo.gest.wait_message(lambda g: g.data == 4, "fingers spread from a 6-byte payload", since=mark)
        self.assertEqual(values(self.myo.status(match=streaming))["malformed values"], "0")

    def test_4_a_silent_dongle_is_an_error_then_recovers(self) -> None:
        mark = self.myo.diagnostics.mark()
        self.fault("silent", 4.0)
        error = self.myo.status(mark, lambda s: s.level == 2 and "does not answer" in s.message,
                                "the silent dongle reported as an error", timeout=20.0)
        self.assertIn("no response", error.message)
        again = self.myo.diagnostics.mark()
        self.myo.status(again, streaming, "streaming again after the silence", timeout=30.0)
        emg = self.myo.emg.mark()
        self.myo.emg.wait_count(200, "EMG after the silence", since=emg)

    def test_5_an_impossible_orientation_is_rejected_and_reported(self) -> None:
        def rejected(status) -> int:
            return int(values(status)["IMU samples out of range"])

        before = rejected(self.myo.status(self.myo.diagnostics.mark(), streaming))
        mark = self.myo.diagnostics.mark()
        imu = self.myo.imu.mark()
        self.fault("imu_out_of_range", 5)
        warned = self.myo.status(mark, lambda s: s.level == 1 and "out of range" in s.message,
                                 "WARN naming the out-of-range IMU samples")
        self.assertIn("quaternion", warned.message)
        # The fault is over once OK comes back; the IMU messages since the fault are then complete.
        self.myo.status(mark, lambda s: streaming(s) and rejected(s) >= before + 5,
                        "OK again with the samples counted")
        messages = self.myo.imu.wait_count(50, "IMU after the fault", since=imu)
        self.assertEqual(rejected(self.myo.status(self.myo.diagnostics.mark(), streaming)), before + 5)
        # The emulator's forearm rolls about x only: an orientation with y or z is the impossible one.
        self.assertTrue(all(abs(m.orientation.y) < 1e-6 and abs(m.orientation.z) < 1e-6 for m in messages))


if __name__ == "__main__":
    rostest.rosrun("myo_ros", "test_myo_faults", TestMyoFaults)
