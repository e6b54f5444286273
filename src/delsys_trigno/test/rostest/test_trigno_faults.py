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

from bento_common.waiting import wait_for

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from trigno_test_support import attach, trigno_status, trigno_statuses

from delsys_trigno.client.settings import StreamerConfig
from delsys_trigno.emulator.sim_signal import COUNTER_EMG_STEP, COUNTER_MODULUS
from delsys_trigno.protocol import FRAME_INTERVAL
from delsys_trigno.srv import InjectFault

STEP = COUNTER_EMG_STEP  # V per count of the emulator's counter signal
MODULUS = COUNTER_MODULUS


def counter_codes(msg) -> np.ndarray:
    """Per row, the sample index (mod 8192) encoded in the first published sensor's column."""
    rows = np.asarray(msg.data).reshape(msg.samples, -1)
    return (np.round(rows[:, 0] / STEP).astype(int) + MODULUS // 2) % MODULUS


class TestTrignoFaults(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_trigno_faults")
        cls.emg, cls.diagnostics, cls.query, cls.fault = attach("/trigno_sim/inject_fault", InjectFault, 20)

    def status(self):
        """Diagnostics published after this call, so that counts are never stale."""
        now = rospy.get_time()
        return wait_for(lambda: trigno_status(self.diagnostics, now), "fresh trigno diagnostics", 30.0)

    def counts(self) -> dict:
        return self.status()[2]

    def wait_streaming(self) -> None:
        wait_for(lambda: self.status()[2]["state"] == "streaming", "streaming again", 60.0)
        self.emg.clear()
        wait_for(lambda: len(self.emg.items()) >= 10, "EMG batches again", 30.0)

    def inject(self, fault: str, **kwargs) -> None:
        reply = self.fault(fault=fault, **kwargs)
        self.assertTrue(reply.success, reply.message)

    def assert_contiguous(self, msgs) -> None:
        """Within a session, every sample is there, in order, whole (codes advance by one)."""
        for m in msgs:
            codes = counter_codes(m)
            np.testing.assert_array_equal(np.diff(codes) % MODULUS, 1)

    def assert_exact(self, msgs) -> None:
        """Every sample has its exact index: the counter encodes the index on the emulator's
        acquisition clock, which runs on while the node is away, and the node started with sample 0."""
        for m in msgs:
            indices = (m.first_sample + np.arange(m.samples)) % MODULUS
            np.testing.assert_array_equal(counter_codes(m), indices, f"batch from {m.first_sample}")

    def test_1_dropped_connection_is_reported_and_recovered(self) -> None:
        sessions = int(self.counts()["sessions"])
        start = rospy.get_time()
        self.inject("close")

        def reported():
            statuses = trigno_statuses(self.diagnostics, start)
            return any(level == 2 and "disconnected" in msg for level, msg, _ in statuses)

        wait_for(reported, "ERROR diagnostics saying disconnected", 30.0)
        self.wait_streaming()
        values = self.counts()
        self.assertGreater(int(values["sessions"]), sessions)
        self.assertGreaterEqual(int(values["emg gaps"]), 1)
        msgs = self.emg.items()
        self.assert_exact(msgs)
        self.assertTrue(all(b.first_sample - a.first_sample == 27 for a, b in zip(msgs, msgs[1:])))
        self.assertEqual(int(values["emg samples dropped"]) % 27, 0, "whole frames lost while away")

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

        wait_for(stalled, "WARN diagnostics saying stalled", 30.0)
        wait_for(lambda: self.status()[2]["state"] == "streaming", "streaming after the stall", 30.0)
        wait_for(lambda: len(self.emg.items()) >= 150, "EMG after the stall", 30.0)
        after = self.counts()
        self.assertEqual(after["emg samples dropped"], before["emg samples dropped"])
        msgs = self.emg.items()
        firsts = np.array([m.first_sample for m in msgs])
        np.testing.assert_array_equal(np.diff(firsts), 27)
        self.assert_contiguous(msgs)
        stamps = np.array([m.header.stamp.to_sec() for m in msgs])
        # One frame apart, up to the stamp filter's catch-up slew (config/trigno.yaml).
        slew = StreamerConfig().catch_up_slew
        np.testing.assert_allclose(np.diff(stamps), FRAME_INTERVAL, atol=slew * FRAME_INTERVAL + 1e-6)

    def test_3_lost_frames_are_counted(self) -> None:
        before = int(self.counts()["emg samples dropped"])
        start = len(self.emg.items()) - 1  # the last batch before the gap
        self.inject("stall_drop", duration=1.0)

        def gap():
            msgs = self.emg.items()[start:]
            for a, b in zip(msgs, msgs[1:]):
                if b.first_sample - a.first_sample != 27:
                    return a, b
            return None

        a, b = wait_for(gap, "a gap in first_sample", 30.0)
        jump = b.first_sample - a.first_sample
        # The counter in the data says how many samples the emulator never sent.
        lost = (counter_codes(b)[0] - counter_codes(a)[-1] - 1) % MODULUS
        self.assertEqual(jump - 27, lost, "first_sample skips exactly the lost samples")
        self.assertLess(abs(lost - 2000), 27 * 4, f"about 1 s of frames lost, {lost} samples")
        wait_for(lambda: int(self.counts()["emg samples dropped"]) - before == lost, "the loss counted", 30.0)

    def test_4_split_writes_keep_alignment(self) -> None:
        self.inject("split", size=37)
        self.emg.clear()
        wait_for(lambda: len(self.emg.items()) >= 40, "EMG while writes are split", 30.0)
        self.inject("split", size=0)
        self.assert_contiguous(self.emg.items())
        self.assertEqual(self.counts()["emg samples misaligned"], "0")

    def test_5_short_write_is_detected(self) -> None:
        self.inject("short_write", stream="emg")
        wait_for(
            lambda: int(self.counts()["emg partial-sample bytes discarded"]) > 0,
            "discarded partial bytes",
            30.0,
        )
        self.wait_streaming()
        self.assert_contiguous(self.emg.items())

    def test_6_misalignment_is_detected_and_repaired(self) -> None:
        self.inject("corrupt", stream="emg", size=2)
        wait_for(lambda: int(self.counts()["emg samples misaligned"]) > 0, "misaligned samples counted", 30.0)
        self.wait_streaming()
        self.assert_contiguous(self.emg.items())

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
        wait_for(lambda: int(self.counts()["sessions"]) > sessions, "a new session", 30.0)
        self.wait_streaming()

    def test_9_emg_beyond_the_sensor_range_is_never_published(self) -> None:
        before = self.counts()
        self.emg.clear()
        start = rospy.get_time()
        self.inject("out_of_range", sensors=[1, 2], duration=1.0, value=1000.0)

        def warned():
            return next((msg for level, msg, _ in trigno_statuses(self.diagnostics, start)
                         if level == 1 and "out of range" in msg), None)

        message = wait_for(warned, "WARN diagnostics naming the out-of-range samples", 30.0)
        self.assertIn("sensor 1", message)
        self.assertIn("sensor 2", message)
        # Positive evidence that the fault is over: the count stops rising and EMG flows on after it.
        wait_for(lambda: self.status()[0] == 0, "diagnostics OK again after the fault", 30.0)
        after_fault = len(self.emg.items())
        wait_for(lambda: len(self.emg.items()) >= after_fault + 10, "EMG after the fault", 30.0)
        values = self.counts()
        rejected = int(values["emg samples out of range"]) - int(before["emg samples out of range"])
        self.assertGreater(rejected, 0)
        self.assertIn("sensor 1:", values["emg out of range by channel"])
        self.assertEqual(values["sessions"], before["sessions"], "an aligned stream is not restarted")
        self.assertEqual(values["emg samples misaligned"], before["emg samples misaligned"])
        msgs = self.emg.items()
        self.assertLessEqual(max(np.max(np.abs(m.data)) for m in msgs), StreamerConfig().emg_range)
        self.assert_contiguous(msgs)


if __name__ == "__main__":
    rostest.rosrun("delsys_trigno", "trigno_faults", TestTrignoFaults)
