#!/usr/bin/env python3
"""bento_trigno as a node: EMG batches in over ROS, JointCommand out, stale EMG, reconfigure, save."""

from __future__ import annotations

import os
import tempfile
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from dynamic_reconfigure.client import Client
from std_srvs.srv import Trigger

from bento_common.waiting import Inbox
from bento_controller.msg import EmgProcessed, JointCommand
from bento_teleop.mapping.emg_config import load_mapping
from delsys_trigno.msg import EmgBatch

RATE = 2000.0
FRAME = 27
SENSORS = 16
TIMEOUT = 20.0


class EmgSource:
    """Publishes 13.5 ms frames of square-wave EMG with settable per-sensor amplitudes [V]."""

    def __init__(self) -> None:
        self.pub = rospy.Publisher("/trigno/emg", EmgBatch, queue_size=10)
        self.amplitudes = np.zeros(SENSORS)
        self.running = False
        self.malformed = False
        self.sample = 0
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        period = FRAME / RATE
        next_time = time.monotonic()
        while not rospy.is_shutdown():
            next_time += period
            if self.running:
                signs = np.where((np.arange(FRAME) + self.sample) % 2 == 0, 1.0, -1.0)
                data = (signs[:, None] * self.amplitudes[None, :]).astype(np.float32).ravel()
                msg = EmgBatch(rate=RATE, first_sample=self.sample, units="V", samples=FRAME)
                msg.header.stamp = rospy.Time.now() - rospy.Duration(period)
                msg.sensor_ids = bytes(range(1, SENSORS + 1))
                msg.data = data.tolist()[: 100 if self.malformed else None]
                self.pub.publish(msg)
                self.sample += FRAME
            time.sleep(max(0.0, next_time - time.monotonic()))


class TestBentoTrignoNode(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_bento_trigno_node")
        cls.source = EmgSource()
        cls.commands, cls.processed, cls.diagnostics = Inbox(), Inbox(), Inbox()
        rospy.Subscriber("/bento/joint_command", JointCommand, cls.commands)
        rospy.Subscriber("/bento_trigno/processed", EmgProcessed, cls.processed)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.diagnostics)
        rospy.wait_for_service("/bento_trigno/save_config", timeout=60.0)
        cls.reconfigure = Client("/bento_trigno", timeout=60.0)
        cls.joint = load_mapping(rospy.get_param("/bento_trigno/config_file")).joint_names[0]

    def wait_for(self, predicate, store: Inbox, what: str):
        """The newest message of ``store`` once it satisfies ``predicate``."""
        return store.wait_for(lambda messages: messages and predicate(messages[-1]) and messages[-1],
                              what, TIMEOUT)

    def status_with(self, predicate, what: str) -> DiagnosticArray:
        """The newest /diagnostics message once one of its statuses satisfies ``predicate``."""
        return self.wait_for(lambda m: any(predicate(s) for s in m.status), self.diagnostics, what)

    def elbow(self, predicate, what: str) -> JointCommand:
        def check(msg):
            return (
                msg.name == [self.joint]
                and list(msg.mode) == [JointCommand.VELOCITY]
                and predicate(msg.velocity[0])
            )

        return self.wait_for(check, self.commands, what)

    def activate(self, biceps: float, triceps: float) -> None:
        amplitudes = np.zeros(SENSORS)
        amplitudes[0:2] = biceps
        amplitudes[2:4] = triceps
        self.source.amplitudes = amplitudes
        self.source.malformed = False
        self.source.running = True

    def test_1_zero_before_emg(self):
        self.elbow(lambda v: v == 0.0, "zero velocity before any EMG")

    def test_2_biceps_positive_triceps_negative(self):
        self.activate(0.0006, 0.0)
        self.elbow(lambda v: v > 0.4, "positive elbow velocity from biceps")
        self.activate(0.0, 0.0006)
        self.elbow(lambda v: v < -0.4, "negative elbow velocity from triceps")
        self.activate(0.0006, 0.0006)
        self.elbow(lambda v: abs(v) < 1e-6, "no motion on co-contraction")
        self.activate(0.01, 0.0)
        self.elbow(lambda v: v == 1.0, "full scale at max (scale 1 rad/s) and no further")

    def test_3_processed_signals_for_plotting(self):
        self.activate(0.0006, 0.0)
        msg = self.wait_for(
            lambda m: 0.55 < m.amplified[0] < 0.65, self.processed, "amplified biceps signal near 0.6"
        )
        self.assertEqual(msg.name, ["biceps_1", "biceps_2", "triceps_1", "triceps_2"])
        self.assertAlmostEqual(msg.threshold[0], 0.05)
        self.assertAlmostEqual(msg.maximum[0], 1.0)
        self.assertTrue(0.0 < msg.output[0] < 1.0)

    def test_4_reconfigure_threshold_changes_output_live(self):
        self.activate(0.0006, 0.0)
        self.elbow(lambda v: v > 0.4, "positive elbow velocity before retuning")
        try:
            self.reconfigure.update_configuration({"ch0_threshold": 0.8, "ch1_threshold": 0.8})
            self.elbow(lambda v: v == 0.0, "zero once the threshold is above the activation")
            refused = self.reconfigure.update_configuration({"ch0_max": 0.1})
            self.assertEqual(refused["ch0_max"], 1.0, "max below threshold must be refused")
        finally:
            self.reconfigure.update_configuration({"ch0_threshold": 0.05, "ch1_threshold": 0.05})
        self.elbow(lambda v: v > 0.4, "positive elbow velocity after restoring")

    def interrupted(self, fault: dict, reported, what: str) -> DiagnosticArray:
        """Drive the elbow, set the ``fault`` attributes of the EMG source, and see the command zeroed
        and the fault ``reported`` on /diagnostics; then good EMG again, and control resumes.

        Returns that report."""
        self.activate(0.0006, 0.0)
        self.elbow(lambda v: v > 0.4, "positive elbow velocity")
        for name, value in fault.items():
            setattr(self.source, name, value)
        self.elbow(lambda v: v == 0.0, f"zero velocity: {what}")
        status = self.status_with(reported, f"diagnostics report: {what}")
        self.activate(0.0006, 0.0)
        self.elbow(lambda v: v > 0.4, f"control resumed after: {what}")
        return status

    def test_5_stale_emg_zeroes_and_control_recovers(self):
        def stalled(status) -> bool:
            return status.name.startswith("bento_trigno") and "no EMG" in status.message

        self.interrupted({"running": False}, stalled, "the EMG stalls")

    def test_6_malformed_batches_are_rejected_and_reported(self):
        status = self.interrupted({"malformed": True}, lambda s: "rejected" in s.message,
                                  "every batch is malformed")
        values = {kv.key: kv.value for s in status.status for kv in s.values}
        self.assertIn("100 values", values["last rejection"])

    def test_7_save_config_writes_tuned_values(self):
        self.reconfigure.update_configuration({"ch2_gain": 1500.0})
        with tempfile.TemporaryDirectory() as directory:
            target = os.path.join(directory, "tuned.yaml")
            rospy.set_param("/bento_trigno/save_file", target)
            reply = rospy.ServiceProxy("/bento_trigno/save_config", Trigger)()
            self.assertTrue(reply.success, reply.message)
            with open(target) as stream:
                saved = yaml.safe_load(stream)
            rospy.set_param("/bento_trigno/save_file", os.path.join(directory, "missing", "tuned.yaml"))
            failed = rospy.ServiceProxy("/bento_trigno/save_config", Trigger)()
        self.reconfigure.update_configuration({"ch2_gain": 1000.0})
        self.assertEqual(saved["channels"][2]["name"], "triceps_1")
        self.assertEqual(saved["channels"][2]["gain"], 1500.0)
        self.assertEqual(saved["filter"], {"type": "exponential", "tau": 0.037})
        self.assertFalse(failed.success)
        self.assertIn("could not save", failed.message)


if __name__ == "__main__":
    rostest.rosrun("bento_teleop", "bento_trigno_node", TestBentoTrignoNode)
