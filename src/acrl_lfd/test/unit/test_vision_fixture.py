"""The vision node's classifier on every frame of the held-out fixture session, rendered at 640x480."""

from __future__ import annotations

import os

import numpy as np
import pytest

rosbag = pytest.importorskip("rosbag")

from acrl_lfd.emulator.camera import CameraScene  # noqa: E402
from acrl_lfd.vision.config import load_vision_config  # noqa: E402
from acrl_lfd.vision.objects import ObjectDetector  # noqa: E402

pytestmark = pytest.mark.ros
HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(HERE, "..", "..", "config")
BAG = os.path.join(HERE, "..", "..", "..", "..", "tests", "bags", "objects_test.bag")


@pytest.fixture(scope="module")
def recording():
    with rosbag.Bag(BAG) as bag:
        scene = [m for _, m, _ in bag.read_messages(topics=["/camera_sim/scene"])]
        answers = [m for _, m, _ in bag.read_messages(topics=["/vision/object"])]
    return scene, answers


def test_the_session_shows_every_object_and_the_empty_scene(recording):
    scene, _ = recording
    shown = {m.object for m in scene}
    assert shown == {"none", "blue_ball", "red_sponge", "yellow_ball"}
    assert len(scene) > 1000


def test_every_frame_of_the_test_session_is_classified_as_what_it_shows(recording):
    scene, _ = recording
    camera = CameraScene.from_file(os.path.join(CONFIG, "camera_scene.yaml"))
    assert (camera.width, camera.height) == (640, 480)
    detector = ObjectDetector(load_vision_config(os.path.join(CONFIG, "vision.yaml")))
    rng = np.random.default_rng(99)
    wrong = []
    for state in scene:
        detection = detector.detect(camera.render(state.object, state.approach, rng), "rgb8")
        if detection.object != state.object or detection.id != state.id:
            wrong.append(
                (state.header.stamp.to_sec(), state.object, round(state.approach, 2), detection.object)
            )
    assert wrong == []


def test_the_recorded_answers_are_those_of_the_scene(recording):
    scene, answers = recording
    assert [m.header.stamp for m in answers] == [m.header.stamp for m in scene]
    assert [m.object for m in answers] == [m.object for m in scene]
