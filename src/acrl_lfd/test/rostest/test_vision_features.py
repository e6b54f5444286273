#!/usr/bin/env python3
"""vision_features on a real roscore: rendered frames in each encoding, scene states through camera_sim."""

from __future__ import annotations

import os
import unittest

import cv2
import numpy as np
import rospy
import rostest
from cv_bridge import CvBridge
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Image

from acrl_lfd.emulator.camera import CameraScene
from acrl_lfd.msg import SceneState, VisionObject
from bento_common.waiting import Inbox, wait_for

OBJECTS = ("blue_ball", "red_sponge", "yellow_ball")
IDS = {"none": 0, "blue_ball": 1, "red_sponge": 2, "yellow_ball": 3}
CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "camera_scene.yaml")


class TestVisionFeatures(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_vision_features")
        cls.objects = Inbox()
        cls.debug = Inbox()
        cls.diagnostics = Inbox()
        rospy.Subscriber("/vision/object", VisionObject, cls.objects)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.diagnostics)
        cls.images = rospy.Publisher("/camera/image_raw", Image, queue_size=1)
        cls.scenes = rospy.Publisher("/camera_sim/scene", SceneState, queue_size=1)
        cls.bridge = CvBridge()
        cls.scene = CameraScene.from_file(CONFIG)
        cls.rng = np.random.default_rng(1)
        wait_for(lambda: cls.images.get_num_connections() > 0 and cls.scenes.get_num_connections() > 0,
                 "vision_features and camera_sim subscribed", 60.0)
        cls.count = 0

    def send_frame(self, frame: np.ndarray, encoding: str) -> VisionObject:
        """Publish one frame with a unique frame_id and return the node's answer to it."""
        type(self).count += 1
        tag = f"frame_{self.count}"
        image = self.bridge.cv2_to_imgmsg(frame, encoding=encoding)
        image.header.frame_id = tag
        image.header.stamp = rospy.Time.now()
        mark = self.objects.mark()

        def answer(messages):
            return next((m for m in messages if m.header.frame_id == tag), None)

        # queue_size 1 drops a frame that meets a busy node: send again until this one is answered.
        for _ in range(20):
            self.images.publish(image)
            try:
                return self.objects.wait_for(answer, f"the answer to {tag}", 3.0, since=mark)
            except AssertionError:
                continue
        self.fail(f"no answer to {tag}")

    def test_rgb8_bgr8_frames_are_classified_in_every_frame_and_none_without_object(self) -> None:
        for encoding in ("rgb8", "bgr8"):
            for k, label in enumerate([*OBJECTS, "none"] * 3):
                rgb = self.scene.render(label, k / 11.0, self.rng)
                frame = rgb if encoding == "rgb8" else np.ascontiguousarray(rgb[..., ::-1])
                out = self.send_frame(frame, encoding)
                self.assertEqual((out.object, out.id), (label, IDS[label]), f"{encoding} frame {k}")
                self.assertEqual(list(out.name), list(OBJECTS))
                self.assertEqual(len(out.fraction), 3)

    def test_mono8_frames_are_read_and_show_no_coloured_object(self) -> None:
        gray = cv2.cvtColor(self.scene.render("blue_ball", 0.5, self.rng), cv2.COLOR_RGB2GRAY)
        out = self.send_frame(gray, "mono8")
        self.assertEqual(out.object, "none")
        self.assertEqual(max(out.fraction), 0.0)

    def test_a_frame_of_an_unsupported_encoding_is_rejected_and_the_next_good_one_is_answered(self) -> None:
        bad = Image(height=2, width=2, encoding="16UC1", step=4, data=bytes(8))
        bad.header.frame_id = "bad_frame"
        mark = self.objects.mark()
        self.images.publish(bad)
        good = self.send_frame(self.scene.render("red_sponge", 0.5, self.rng), "rgb8")
        self.assertEqual(good.object, "red_sponge")
        self.assertFalse(any(m.header.frame_id == "bad_frame" for m in self.objects.items(mark)))
        status = self.diagnostics.wait_message(
            lambda a: any(s.name.startswith("vision_features") and any(
                kv.key == "bad frames" and int(kv.value) >= 1 for kv in s.values) for s in a.status),
            "diagnostics counting the bad frame", 30.0)
        self.assertTrue(status.status)

    def test_the_debug_image_shows_the_masks_while_someone_listens(self) -> None:
        sub = rospy.Subscriber("/vision/debug_image", Image, self.debug)
        try:
            wait_for(lambda: sub.get_num_connections() > 0, "the debug image connection", 30.0)
            mark = self.debug.mark()
            self.send_frame(self.scene.render("yellow_ball", 1.0, self.rng), "rgb8")
            image = self.debug.wait_count(1, "a debug image", 30.0, since=mark)[0]
            self.assertEqual(image.encoding, "bgr8")
            array = self.bridge.imgmsg_to_cv2(image)
            self.assertEqual(array.shape, (240, 320, 3))  # downscale 2
            painted = np.all(array == (0, 230, 255), axis=2).sum()  # yellow_ball's display colour, BGR
            self.assertGreater(painted, 100)
        finally:
            sub.unregister()

    def test_scene_states_render_through_camera_sim_and_are_classified(self) -> None:
        for k, label in enumerate(["none", *OBJECTS, "none"]):
            tag_time = rospy.Time(1000 + k)
            mark = self.objects.mark()
            state = SceneState(object=label, id=IDS[label], approach=0.3)
            state.header.stamp = tag_time
            for _ in range(20):
                self.scenes.publish(state)
                try:
                    out = self.objects.wait_message(lambda m, t=tag_time: m.header.stamp == t,
                                                    f"the answer to scene {k}", 3.0, since=mark)
                    break
                except AssertionError:
                    continue
            else:
                self.fail(f"no answer to scene {k}")
            self.assertEqual(out.object, label)
            self.assertEqual(out.header.frame_id, "camera")


if __name__ == "__main__":
    rostest.rosrun("acrl_lfd", "vision_features_test", TestVisionFeatures)
