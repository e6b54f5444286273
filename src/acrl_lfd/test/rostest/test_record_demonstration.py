#!/usr/bin/env python3
"""record_demonstration.launch sim:=true: a 30 s demonstration through the real nodes, as train reads it."""

from __future__ import annotations

import glob
import os
import unittest

import numpy as np
import rosbag
import rospy
import rostest

from acrl_lfd.cli.check_demonstration import main as check_main
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.check import check_demonstration
from acrl_lfd.demonstrations.dataset import load_dataset
from bento_common.waiting import wait_for

RECORDED = 30.0  # [s], the test launch's duration (rosbag's start-up on a loaded machine takes some of it)
RATE_TOLERANCE = 0.25  # receive times of a loaded machine bunch up
# The arm's bus loop publishes at up to 50 Hz, as fast as the CPU lets it: with two cores under a load
# average of 24 it ran at 33 Hz; the devices clocked by their own hardware keep their rates.
SLOWEST = {"/bento/joint_states": 0.5}
# Nominal rates [Hz]: a Trigno frame is 13.5 ms; the glove server sends 25 records/s; the arm's bus
# loop publishes joint states at 50 Hz; a target per glove sample.
RATES = {"/trigno/emg": 1 / 0.0135, "/trigno/imu": 1 / 0.0135, "/cyberglove/calibrated/joint_states": 25.0,
         "/bento/joint_states": 50.0, "/lfd/targets": 25.0}


def _chunks(prefix: str) -> list:
    return sorted(glob.glob(prefix + "_*.bag"), key=lambda p: int(p[len(prefix) + 1 : -4]))


class TestRecordDemonstration(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_record_demonstration")
        prefix = rospy.get_param("~bag")[: -len(".bag")]
        # The recorder closes its last chunk (no .active file left) once the 30 s are recorded.
        wait_for(lambda: _chunks(prefix) and not glob.glob(prefix + "_*.bag.active"),
                 "the recording's closed chunks", 180.0)
        cls.chunks = _chunks(prefix)
        cls.config = load_config("lfd.yaml")

    def test_the_recording_is_split_and_spans_the_duration(self) -> None:
        self.assertGreater(len(self.chunks), 1, "1 MB chunks: a crash loses only the current one")
        result = check_demonstration(self.chunks, self.config)
        span = result.topics["/trigno/emg"].span
        self.assertTrue(0.6 * RECORDED < span <= RECORDED + 1.0, span)

    def test_every_topic_at_its_rate_without_gaps(self) -> None:
        result = check_demonstration(self.chunks, self.config)
        found = {t: (round(result.topics[t].rate, 1), result.topics[t].gaps(result.max_gap)) for t in RATES}
        def fits(topic: str, rate: float) -> bool:
            return SLOWEST.get(topic, 1 - RATE_TOLERANCE) <= rate / RATES[topic] <= 1 + RATE_TOLERANCE

        wrong = {t: (rate, gaps) for t, (rate, gaps) in found.items() if gaps or not fits(t, rate)}
        self.assertEqual(wrong, {}, f"rates [Hz] and gaps of {found}")

    def test_check_demonstration_accepts_it_and_train_reads_it(self) -> None:
        self.assertEqual(check_main(self.chunks), 0)
        data = load_dataset(self.chunks, self.config)
        self.assertGreater(data.duration, 0.6 * RECORDED)
        self.assertGreater(np.ptp(data.elbow_angle), 0.5, "the subject curled the emulated elbow")
        self.assertGreater(np.ptp(data.targets, axis=0).min(), 0.5, "every learned joint was demonstrated")

    def test_the_emulated_wrist_and_hand_followed_the_glove_and_imu(self) -> None:
        joints, targets = [], []
        for path in self.chunks:
            with rosbag.Bag(path) as bag:
                for topic, msg, _ in bag.read_messages(topics=["/bento/joint_states", "/lfd/targets"]):
                    row = (msg.header.stamp.to_sec(), dict(zip(msg.name, msg.position)))
                    (joints if topic == "/bento/joint_states" else targets).append(row)
        joint_t = np.array([t for t, _ in joints])
        target_t = np.array([t for t, _ in targets])
        following = {}
        for name in ("wrist_rotation", "wrist_flexion", "hand"):
            wanted = np.array([d[name] for _, d in targets])
            # the servo lags the target by its travel time: compare with the arm 0.2 s later
            actual = np.interp(target_t + 0.2, joint_t, [d[name] for _, d in joints])
            following[name] = (np.corrcoef(actual, wanted)[0, 1], np.mean(np.abs(actual - wanted)))
        poor = {k: v for k, v in following.items() if not (v[0] > 0.9 and v[1] < 0.15)}
        self.assertEqual(poor, {}, f"correlation and mean error [rad] of {following}")

    def test_the_drivers_reached_the_emulators_on_the_other_address(self) -> None:
        self.assertEqual(rospy.get_param("/trigno/host"), "127.0.0.2")
        self.assertEqual(rospy.get_param("/trigno_sim/host"), "127.0.0.2")
        self.assertEqual(rospy.get_param("/cyberglove/host"), "127.0.0.2")

    def test_a_truncated_chunk_is_named(self) -> None:
        cut = os.path.join(os.path.dirname(self.chunks[0]), "cut.bag")
        with open(self.chunks[0], "rb") as source, open(cut, "wb") as out:
            out.write(source.read()[:-5000])
        result = check_demonstration([cut], self.config)
        self.assertTrue(any("unindexed" in note for note in result.notes), result.notes)


if __name__ == "__main__":
    rostest.rosrun("acrl_lfd", "test_record_demonstration", TestRecordDemonstration)
