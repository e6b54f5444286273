#!/usr/bin/env python3
"""EMG control end to end: emulated muscle activation on the Trigno sensors moves the elbow command,
and EMG beyond the sensors' range does not.

trigno_sim (the base station's TCP protocol) -> trigno -> /trigno/emg -> bento_trigno ->
/bento/joint_command, with the thesis's placement: sensors 1-2 over the biceps, 3-4 over the triceps.
"""

from __future__ import annotations

import os
import sys
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from dynamic_reconfigure.client import Client

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from emg_test_support import ACTIVE, BICEPS, ELBOW, TIMEOUT, TRICEPS, Latest, wait_for

from bento_common.waiting import Inbox
from bento_controller.msg import JointCommand
from delsys_trigno.srv import InjectFault, Query, SetActivation


class TestEmgToJointCommand(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_emg_to_joint_command")
        cls.commands = Latest("/bento/joint_command", JointCommand)
        cls.diagnostics = Latest("/diagnostics", DiagnosticArray)
        for service in ("/trigno_sim/set_activation", "/trigno_sim/inject_fault", "/trigno/query"):
            rospy.wait_for_service(service, timeout=60.0)
        cls.set_activation = rospy.ServiceProxy("/trigno_sim/set_activation", SetActivation)
        cls.inject_fault = rospy.ServiceProxy("/trigno_sim/inject_fault", InjectFault)
        cls.query = rospy.ServiceProxy("/trigno/query", Query)
        cls.reconfigure = Client("/bento_trigno", timeout=60.0)

    def setUp(self) -> None:
        self.activate(0.0, 0.0)

    def activate(self, biceps: float, triceps: float) -> None:
        levels = [biceps] * len(BICEPS) + [triceps] * len(TRICEPS)
        reply = self.set_activation(sensors=list(BICEPS + TRICEPS), levels=levels)
        self.assertTrue(reply.success, reply.message)

    def elbow(self, predicate, what: str, timeout: float = TIMEOUT) -> float:
        def latest_matches():
            messages = self.commands.snapshot()
            if not messages or messages[-1].name != [ELBOW]:
                return None
            msg = messages[-1]
            self.assertEqual(list(msg.mode), [JointCommand.VELOCITY])
            return [msg.velocity[0]] if predicate(msg.velocity[0]) else None

        return wait_for(latest_matches, what, timeout)[0]

    def status(self, prefix: str):
        for array in reversed(self.diagnostics.snapshot()):
            for status in array.status:
                if status.name.startswith(prefix):
                    return status.level, status.message, {kv.key: kv.value for kv in status.values}
        return None

    def inject(self, fault: str, **fields) -> None:
        reply = self.inject_fault(fault=fault, **fields)
        self.assertTrue(reply.success, reply.message)

    def test_1_rest_gives_zero(self):
        wait_for(
            lambda: (self.status("bento_trigno") or (None,))[0] == 0,
            "bento_trigno diagnostics OK (EMG arriving)",
        )
        self.elbow(lambda v: v == 0.0, "zero elbow velocity with the muscles at rest")

    def test_2_biceps_flex_triceps_extend(self):
        self.activate(ACTIVE, 0.0)
        self.elbow(lambda v: 0.1 < v < 1.0, "a proportional positive elbow velocity from the biceps")
        self.activate(0.0, ACTIVE)
        self.elbow(lambda v: -1.0 < v < -0.1, "a proportional negative elbow velocity from the triceps")
        self.activate(1.0, 0.0)
        self.elbow(lambda v: v == 1.0, "full scale (1 rad/s) with a strong biceps contraction")
        self.activate(0.0, 0.0)
        self.elbow(lambda v: v == 0.0, "zero again at rest")

    def test_3_reconfigured_threshold_changes_the_output_live(self):
        self.activate(ACTIVE, 0.0)
        self.elbow(lambda v: v > 0.1, "positive elbow velocity before retuning")
        try:
            self.reconfigure.update_configuration({"ch0_threshold": 0.95, "ch1_threshold": 0.95})
            self.elbow(lambda v: v == 0.0, "zero once the biceps threshold is above the activation")
        finally:
            self.reconfigure.update_configuration({"ch0_threshold": 0.05, "ch1_threshold": 0.05})
        self.elbow(lambda v: v > 0.1, "positive elbow velocity with the threshold restored")

    def test_4_dropped_connection_is_reported_and_recovered(self):
        self.activate(ACTIVE, 0.0)
        self.elbow(lambda v: v > 0.1, "positive elbow velocity before the drop")
        _, _, before = wait_for(lambda: self.status("trigno:"), "trigno diagnostics")
        self.inject("close")
        wait_for(
            lambda: int(self.status("trigno:")[2]["sessions"]) > int(before["sessions"]),
            "the trigno node to reconnect (a new session)",
        )
        _, _, after = self.status("trigno:")
        self.assertGreater(int(after["connection errors"]), int(before["connection errors"]))
        self.assertTrue(after["last error"], "the drop must be reported in diagnostics")
        wait_for(lambda: self.status("trigno:")[1].startswith("streaming"), "trigno streaming again")
        self.elbow(lambda v: v > 0.1, "positive elbow velocity after the reconnection")

    def test_5_stall_trips_the_watchdog_to_zero(self):
        self.activate(ACTIVE, 0.0)
        self.elbow(lambda v: v > 0.1, "positive elbow velocity before the stall")
        self.inject("stall", duration=2.0)
        self.elbow(lambda v: v == 0.0, "zero elbow velocity while the EMG stream stalls", timeout=1.9)
        wait_for(
            lambda: "no EMG" in self.status("bento_trigno")[1], "bento_trigno diagnostics reporting the stall"
        )
        self.elbow(lambda v: v > 0.1, "positive elbow velocity once data flows again")

    def test_6_malformed_reply_gives_a_clear_error(self):
        self.activate(ACTIVE, 0.0)
        self.inject("malformed_reply", reply="\u00ff\u00fe\r\n\r\n")
        reply = self.query(command="VERSION?")
        self.assertFalse(reply.success)
        self.assertIn("non-ASCII", reply.reply)
        # The client drops the session that answered garbage and opens a new one: control resumes.
        wait_for(lambda: self.query(command="VERSION?").success, "queries answered again after the bad reply")
        self.elbow(lambda v: v > 0.1, "positive elbow velocity after the bad reply")

    def test_7_absurd_emg_does_not_move_the_elbow(self):
        self.elbow(lambda v: v == 0.0, "zero elbow velocity at rest before the fault")
        commands = Inbox()
        topic = "/bento/joint_command"
        commands.subscriber = rospy.Subscriber(topic, JointCommand, commands, queue_size=1000)
        commands.wait_count(5, "elbow commands recorded at rest")
        self.inject("out_of_range", sensors=list(BICEPS), duration=2.0, value=1000.0)
        level, message, values = wait_for(
            lambda: self.status("trigno:") if "out of range" in self.status("trigno:")[1] else None,
            "trigno diagnostics reporting the out-of-range EMG")
        self.assertEqual(level, 1, message)
        for sensor in BICEPS:
            self.assertIn(f"sensor {sensor}:", values["emg out of range by channel"])
        wait_for(lambda: self.status("trigno:")[0] == 0, "trigno diagnostics OK once the fault is over")
        mark = commands.mark()
        wait_for(lambda: (self.status("bento_trigno") or (None,))[0] == 0, "bento_trigno receiving EMG again")
        commands.wait_count(5, "elbow commands after the fault", since=mark)
        commands.subscriber.unregister()
        velocities = [m.velocity[0] for m in commands.items() if list(m.name) == [ELBOW]]
        # Rest EMG gives exactly zero; so did +-1000 V on the biceps, which never reached the mapping.
        self.assertEqual(set(velocities), {0.0})


if __name__ == "__main__":
    rostest.rosrun("bento_lfd_tests", "emg_to_joint_command", TestEmgToJointCommand)
