#!/usr/bin/env python3
"""trigno node under base-station faults: each is reported in /diagnostics and streaming recovers.

The emulator runs its counter signal, so every published sample can be checked for its index.
"""

from __future__ import annotations

import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from trigno_test_support import Recorder, trigno_status, trigno_statuses, wait_for

from delsys_trigno.msg import EmgBatch
from delsys_trigno.srv import InjectFault, Query

STEP = 2.0e-6  # V per count of the emulator's counter signal
MODULUS = 8192


def counter_codes(msg) -> np.ndarray:
    """Per row, the sample index (mod 8192) encoded in the first published sensor's column."""
    rows = np.asarray(msg.data).reshape(msg.samples, -1)
    return (np.round(rows[:, 0] / STEP).astype(int) + MODULUS // 2) % MODULUS


class TestTrignoFaults(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_trigno_faults")
        cls.emg = Recorder("/trigno/emg", EmgBatch)
        cls.diagnostics = Recorder("/diagnostics", DiagnosticArray)
        rospy.wait_for_service("/trigno/query", timeout=60.0)
        rospy.wait_for_service("/trigno_sim/inject_fault", timeout=60.0)
        cls.query = rospy.ServiceProxy("/trigno/query", Query)
        cls.fault = rospy.ServiceProxy("/trigno_sim/inject_fault", InjectFault)
        wait_for(lambda: len(cls.emg.snapshot()) >= 20, 60.0, "EMG batches")

    def status(self):
        """Diagnostics published after this call, so that counts are never stale."""
        now = rospy.get_time()
        return wait_for(lambda: trigno_status(self.diagnostics, now), 30.0, "fresh trigno diagnostics")

    def counts(self) -> dict:
        return self.status()[2]

    def wait_streaming(self) -> None:
        wait_for(lambda: self.status()[2]["state"] == "streaming", 60.0, "streaming again")
        self.emg.clear()
        wait_for(lambda: len(self.emg.snapshot()) >= 10, 30.0, "EMG batches again")

    def inject(self, fault: str, **kwargs) -> None:
        reply = self.fault(fault=fault, **kwargs)
        self.assertTrue(reply.success, reply.message)

    def assert_contiguous(self, msgs) -> None:
        """Within a session, every sample is there, in order, whole (codes advance by one)."""
        for m in msgs:
            codes = counter_codes(m)
            np.testing.assert_array_equal(np.diff(codes) % MODULUS, 1)

    def test_1_dropped_connection_is_reported_and_recovered(self) -> None:
        sessions = int(self.counts()["sessions"])
        start = rospy.get_time()
        self.inject("close")

        def reported():
            statuses = trigno_statuses(self.diagnostics, start)
            return any(level == 2 and "disconnected" in msg for level, msg, _ in statuses)

        wait_for(reported, 30.0, "ERROR diagnostics saying disconnected")
        self.wait_streaming()
        values = self.counts()
        self.assertGreater(int(values["sessions"]), sessions)
        self.assertGreaterEqual(int(values["emg gaps"]), 1)
        msgs = self.emg.snapshot()
        self.assert_contiguous(msgs)
        self.assertTrue(all(b.first_sample - a.first_sample == 27 for a, b in zip(msgs, msgs[1:])))

    def test_2_network_stall_backlog_loses_nothing(self) -> None:
        before = self.counts()
        self.emg.clear()
        start = rospy.get_time()
        self.inject("stall", duration=1.2)

        def stalled():
            return any(
                level == 1 and v["state"] == "stalled"
                for level, _, v in trigno_statuses(self.diagnostics, start)
            )

        wait_for(stalled, 30.0, "WARN diagnostics saying stalled")
        wait_for(lambda: self.status()[2]["state"] == "streaming", 30.0, "streaming after the stall")
        wait_for(lambda: len(self.emg.snapshot()) >= 150, 30.0, "EMG after the stall")
        after = self.counts()
        self.assertEqual(after["emg samples dropped"], before["emg samples dropped"])
        msgs = self.emg.snapshot()
        firsts = np.array([m.first_sample for m in msgs])
        np.testing.assert_array_equal(np.diff(firsts), 27)
        self.assert_contiguous(msgs)
        stamps = np.array([m.header.stamp.to_sec() for m in msgs])
        # One frame apart, up to the stamp filter's catch-up slew (0.02 s/s in config/trigno.yaml).
        np.testing.assert_allclose(np.diff(stamps), 0.0135, atol=0.02 * 0.0135 + 1e-6)

    def test_3_lost_frames_are_counted(self) -> None:
        before = int(self.counts()["emg samples dropped"])
        start = len(self.emg.snapshot()) - 1  # the last batch before the gap
        self.inject("stall_drop", duration=1.0)

        def gap():
            msgs = self.emg.snapshot()[start:]
            for a, b in zip(msgs, msgs[1:]):
                if b.first_sample - a.first_sample != 27:
                    return a, b
            return None

        a, b = wait_for(gap, 30.0, "a gap in first_sample")
        jump = b.first_sample - a.first_sample
        # The counter in the data says how many samples the emulator never sent.
        lost = (counter_codes(b)[0] - counter_codes(a)[-1] - 1) % MODULUS
        self.assertEqual(jump - 27, lost, "first_sample skips exactly the lost samples")
        self.assertLess(abs(lost - 2000), 27 * 4, f"about 1 s of frames lost, {lost} samples")
        wait_for(lambda: int(self.counts()["emg samples dropped"]) - before == lost, 30.0, "the loss counted")

    def test_4_split_writes_keep_alignment(self) -> None:
        self.inject("split", size=37)
        self.emg.clear()
        wait_for(lambda: len(self.emg.snapshot()) >= 40, 30.0, "EMG while writes are split")
        self.inject("split", size=0)
        self.assert_contiguous(self.emg.snapshot())
        self.assertEqual(self.counts()["emg samples misaligned"], "0")

    def test_5_short_write_is_detected(self) -> None:
        self.inject("short_write", stream="emg")
        wait_for(
            lambda: int(self.counts()["emg partial-sample bytes discarded"]) > 0,
            30.0,
            "discarded partial bytes",
        )
        self.wait_streaming()
        self.assert_contiguous(self.emg.snapshot())

    def test_6_misalignment_is_detected_and_repaired(self) -> None:
        self.inject("corrupt", stream="emg", size=2)
        wait_for(lambda: int(self.counts()["emg samples misaligned"]) > 0, 30.0, "misaligned samples counted")
        self.wait_streaming()
        self.assert_contiguous(self.emg.snapshot())

    def test_7_malformed_reply_gives_a_clear_error(self) -> None:
        self.inject("malformed_reply", reply="\u00ff\u00fe\r\n\r\n")
        reply = self.query("VERSION?")
        self.assertFalse(reply.success)
        self.assertIn("non-ASCII", reply.reply)
        self.wait_streaming()
        self.assertTrue(self.query("VERSION?").success)

    def test_8_stop_trigger_restarts_streaming(self) -> None:
        sessions = int(self.counts()["sessions"])
        self.inject("trigger_stop")
        wait_for(lambda: int(self.counts()["sessions"]) > sessions, 30.0, "a new session")
        self.wait_streaming()


if __name__ == "__main__":
    rostest.rosrun("delsys_trigno", "trigno_faults", TestTrignoFaults)
