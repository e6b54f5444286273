#!/usr/bin/env python3
"""trigno node against trigno_sim: topics and their contents, stamps, diagnostics, ~query, activation."""

from __future__ import annotations

import os
import sys
import unittest

import numpy as np
import rospy
import rostest

from bento_common.waiting import wait_for

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from trigno_test_support import attach, record, trigno_status

from delsys_trigno.client.settings import StreamerConfig
from delsys_trigno.msg import Activation, AuxBatch, Roll
from delsys_trigno.protocol import FRAME_INTERVAL as FRAME
from delsys_trigno.srv import SetActivation

SHIPPED = StreamerConfig()  # the node runs with config/trigno.yaml, whose values these are
MAX_SLEW, CATCH_UP_SLEW = SHIPPED.max_slew, SHIPPED.catch_up_slew  # the stamp filter's bounds [s/s]
STAMP_RESOLUTION = 1e-6  # float seconds of a wall-clock stamp, rounded


class TestTrignoNode(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_trigno_node")
        cls.acc = record("/trigno/acc", AuxBatch)
        cls.imu = record("/trigno/imu", AuxBatch)
        cls.emg, cls.diagnostics, cls.query, cls.set_activation = attach(
            "/trigno_sim/set_activation", SetActivation, 150)

    def test_emg_batches(self) -> None:
        msgs = self.emg.items()
        for m in msgs:
            self.assertEqual(list(m.sensor_ids), [1, 2, 3, 4, 5])
            self.assertEqual(m.units, "V")
            self.assertEqual(m.samples, 27)
            self.assertEqual(len(m.data), 27 * 5)
            self.assertAlmostEqual(m.rate, 2000.0, places=6)
            self.assertEqual(m.header.frame_id, "trigno")
        data = np.concatenate([np.asarray(m.data) for m in msgs])
        self.assertLessEqual(np.max(np.abs(data)), 0.011)
        self.assertGreater(np.std(data), 0.0)
        firsts = np.array([m.first_sample for m in msgs])
        np.testing.assert_array_equal(np.diff(firsts), 27)

    def test_stamps_follow_the_sample_counter(self) -> None:
        msgs = self.emg.items()
        stamps = np.array([m.header.stamp.to_sec() for m in msgs])
        firsts = np.array([m.first_sample for m in msgs], dtype=float)
        self.assertTrue(np.all(np.diff(stamps) > 0), "stamps must increase")
        # Stamp = anchor + index / rate, the anchor moving per frame by at most the stamp filter's
        # slews (config/trigno.yaml): batch spacing is one frame, whatever the load did to arrivals.
        anchor = stamps - firsts / 2000.0
        step = np.diff(anchor)
        self.assertGreaterEqual(step.min(), -CATCH_UP_SLEW * FRAME - STAMP_RESOLUTION)
        self.assertLessEqual(step.max(), MAX_SLEW * FRAME + STAMP_RESOLUTION)
        np.testing.assert_allclose(np.diff(stamps), FRAME, atol=CATCH_UP_SLEW * FRAME + STAMP_RESOLUTION)
        newest = msgs[-1].header.stamp.to_sec() + 26 / 2000.0
        self.assertLess(abs(rospy.get_time() - newest), 1.0, "stamps are wall-clock times")

    def test_acc_and_orientation(self) -> None:
        wait_for(lambda: len(self.imu.items()) >= 20, "IMU batches", 30.0)
        acc = self.acc.items()[-1]
        self.assertEqual(list(acc.sensor_ids), [1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5, 5, 5])
        self.assertEqual(list(acc.channel_names[:3]), ["acc_x", "acc_y", "acc_z"])
        self.assertEqual(set(acc.units), {"g"})
        self.assertEqual(acc.samples, 2)
        xyz = np.asarray(acc.data).reshape(2, 5, 3)
        np.testing.assert_allclose(np.linalg.norm(xyz, axis=2), 1.0, atol=0.1)
        imu = self.imu.items()[-1]
        self.assertEqual(list(imu.sensor_ids), [5, 5, 5, 5])
        self.assertEqual(list(imu.channel_names), ["quat_w", "quat_x", "quat_y", "quat_z"])
        self.assertEqual(list(imu.units), ["1"] * 4)
        quat = np.asarray(imu.data).reshape(2, 4)
        np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-4)
        rolls = [2 * np.arctan2(m.data[1], m.data[0]) for m in self.imu.items()]
        self.assertGreater(np.ptp(rolls), 0.05, "the wrist sensor's roll follows the profile")

    def test_diagnostics(self) -> None:
        status = wait_for(lambda: trigno_status(self.diagnostics), "trigno diagnostics", 30.0)
        level, message, values = status
        self.assertEqual(level, 0, message)
        self.assertEqual(values["state"], "streaming")
        self.assertGreater(int(values["emg samples received"]), 0)
        self.assertEqual(values["emg samples dropped"], "0")
        self.assertEqual(values["emg samples misaligned"], "0")
        self.assertAlmostEqual(float(values["emg rate nominal [Hz]"]), 2000.0)
        wait_for(
            lambda: abs(float(trigno_status(self.diagnostics)[2]["emg rate measured [Hz]"]) - 2000) < 300,
            "a measured EMG rate near 2000 Hz",
            30.0,
        )

    def test_query_passes_through(self) -> None:
        reply = self.query("SENSOR 5 MODE?")
        self.assertTrue(reply.success)
        self.assertEqual(reply.reply, "66")
        reply = self.query("NO SUCH COMMAND")
        self.assertFalse(reply.success)
        self.assertEqual(reply.reply, "INVALID COMMAND")
        reply = self.query("SENSOR 9 TYPE?")
        self.assertFalse(reply.success)
        self.assertEqual(reply.reply, "CANNOT COMPLETE")
        self.assertTrue(self.query("SENSOR 1 CHANNEL 1 UNITS?").reply == "V")

    def test_activation_changes_the_emg(self) -> None:
        def rms(sensor_index: int, msgs) -> float:
            data = np.concatenate([np.asarray(m.data).reshape(m.samples, -1)[:, sensor_index] for m in msgs])
            return float(np.sqrt(np.mean(data**2)))

        self.assertTrue(self.set_activation([3], [1.0]).success)
        self.emg.clear()
        wait_for(lambda: len(self.emg.items()) >= 40, "EMG after activation", 30.0)
        msgs = self.emg.items()[10:]
        self.assertGreater(rms(2, msgs), 1e-3)
        self.assertLess(rms(0, msgs), 1e-4)
        self.assertTrue(self.set_activation([3], [0.0]).success)
        self.assertFalse(self.set_activation([3], [2.0]).success)

    def test_streamed_activation_and_roll_drive_the_wire_and_are_released(self) -> None:
        activation = rospy.Publisher("/trigno_sim/activation", Activation, queue_size=10)
        roll = rospy.Publisher("/trigno_sim/roll", Roll, queue_size=10)
        wait_for(lambda: activation.get_num_connections() and roll.get_num_connections(),
                 "trigno_sim's live inputs", 30.0)

        def sensor4_rms(msgs) -> float:
            data = np.concatenate([np.asarray(m.data).reshape(m.samples, -1)[:, 3] for m in msgs])
            return float(np.sqrt(np.mean(data**2)))

        def wrist_roll() -> float:
            quat = self.imu.items()[-1].data
            return float(2 * np.arctan2(quat[1], quat[0]))

        rate = rospy.Rate(50)
        self.emg.clear()
        while len(self.emg.items()) < 40 and not rospy.is_shutdown():
            activation.publish(Activation(sensors=[4], levels=[1.0]))
            roll.publish(Roll(sensors=[5], rolls=[1.2]))
            rate.sleep()
        self.assertGreater(sensor4_rms(self.emg.items()[10:]), 1e-3)
        self.assertAlmostEqual(wrist_roll(), 1.2, delta=0.02)
        # The stream stops: the sensor rests again and the wrist follows its profile.
        wait_for(lambda: len(self.emg.items()) > 20 and sensor4_rms(self.emg.items()[-20:]) < 1e-4,
                 "sensor 4 at rest once its stream stopped", 10.0)
        wait_for(lambda: abs(wrist_roll() - 1.2) > 0.05, "the wrist back on its roll profile", 10.0)


if __name__ == "__main__":
    rostest.rosrun("delsys_trigno", "trigno_node", TestTrignoNode)
