"""Checks shared by the myo_ros rostests: recording topics and judging what one armband published."""

from __future__ import annotations

import math

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Imu
from std_msgs.msg import UInt8

from bento_common.waiting import Inbox
from myo_ros.msg import EmgArray, MyoArm

RATES = {"raw": 200.0, "filtered": 200.0, "preprocessed": 50.0}
SLEW = 0.02  # catch_up_slew of config/myo_raw.yaml [s/s]: how far the stamp anchor may move per second


class Armband:
    """Everything one myo_raw node publishes, under `prefix` (e.g. "/" or "/myo_left/")."""

    def __init__(self, prefix: str = "/") -> None:
        self.prefix = prefix
        self.emg, self.imu, self.arm, self.gest = Inbox(), Inbox(), Inbox(), Inbox()
        self.diagnostics = Inbox()
        rospy.Subscriber(prefix + "myo_emg", EmgArray, self.emg, queue_size=2000)
        rospy.Subscriber(prefix + "myo_imu", Imu, self.imu, queue_size=500)
        rospy.Subscriber(prefix + "myo_arm", MyoArm, self.arm)
        rospy.Subscriber(prefix + "myo_gest", UInt8, self.gest)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.diagnostics)

    def status(self, since: int = 0, match=lambda s: True, what: str = "a myo_raw status",
               timeout: float = 30.0):
        """The first myo_raw status of this armband's namespace for which `match` holds."""
        name = self.name()

        def found(arrays):
            for array in arrays:
                for status in array.status:
                    if status.name == name and match(status):
                        return status
            return None

        return self.diagnostics.wait_for(found, what, timeout, since)

    def name(self) -> str:
        return f"myo_raw: {self.prefix.strip('/') or 'Myo'} armband"


def values(status) -> dict:
    return {kv.key: kv.value for kv in status.values}


def check_emg(test, messages, mode: str) -> None:
    rate = RATES[mode]
    stamps = [m.header.stamp.to_sec() for m in messages]
    test.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])), "EMG stamps must increase")
    # One message per sample, stamped by the sample clock: spacing 1/rate within the anchor's slew.
    per_packet = 2 if rate == 200.0 else 1
    slack = SLEW * per_packet / rate + 2e-6
    for a, b in zip(stamps, stamps[1:]):
        test.assertAlmostEqual(b - a, 1.0 / rate, delta=slack)
    span_rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    test.assertAlmostEqual(span_rate, rate, delta=0.02 * rate)
    low, high = (-128, 127) if mode != "preprocessed" else (0, 1023)
    for m in messages:
        test.assertEqual(len(m.data), 8)
        test.assertEqual(m.header.frame_id, "myo")
        test.assertTrue(all(low <= v <= high for v in m.data))
    test.assertGreater(len({tuple(m.data) for m in messages}), 10, "EMG must vary")


def check_imu(test, messages) -> None:
    stamps = [m.header.stamp.to_sec() for m in messages]
    test.assertAlmostEqual((len(stamps) - 1) / (stamps[-1] - stamps[0]), 50.0, delta=1.0)
    for m in messages:
        q = m.orientation
        test.assertAlmostEqual(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0, places=6)
        # The emulated forearm rolls about x by at most 0.5 rad: w = cos(angle/2) >= 0.968. Had w
        # been put into x (the public drivers' mistake), x would be near 1 instead.
        test.assertGreater(q.w, 0.96)
        test.assertLess(abs(q.x), 0.26)
        a = m.linear_acceleration
        test.assertAlmostEqual(math.sqrt(a.x ** 2 + a.y ** 2 + a.z ** 2), 9.80665, delta=0.05)
        test.assertEqual(list(m.orientation_covariance), [0.0] * 9)  # unknown
    test.assertGreater(max(abs(m.angular_velocity.x) for m in messages), 0.05, "the gyro reads rad/s")
