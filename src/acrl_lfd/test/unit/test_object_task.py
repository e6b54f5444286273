"""The three-object task: trials, object-dependent grasps, what the camera and the Myo see, the bag."""

from __future__ import annotations

import copy
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

rosbag = pytest.importorskip("rosbag")

from acrl_lfd.cli import predict  # noqa: E402
from acrl_lfd.config import load_config, package_config_path  # noqa: E402
from acrl_lfd.emulator.camera import CameraScene  # noqa: E402
from acrl_lfd.subject.object_recording import write_object_session  # noqa: E402
from acrl_lfd.subject.object_task import ObjectTaskSubject, check_task  # noqa: E402
from acrl_lfd.vision.config import load_vision_config  # noqa: E402
from bento_common.validation import ConfigError, read_yaml_mapping  # noqa: E402

pytestmark = pytest.mark.ros
OBJECTS = ["blue_ball", "red_sponge", "yellow_ball"]
TYPES = {
    "/myo_emg": "myo_ros/EmgArray",
    "/bento/joint_states": "sensor_msgs/JointState",
    "/lfd/targets": "sensor_msgs/JointState",
    "/camera_sim/scene": "acrl_lfd/SceneState",
    "/vision/object": "acrl_lfd/VisionObject",
}


@pytest.fixture(scope="module")
def task():
    return read_yaml_mapping(package_config_path("acrl_lfd", "object_task.yaml"))


@pytest.fixture(scope="module")
def subject(task):
    override = {**task["subject"], "session": {**task["subject"]["session"], "duration": 30.0, "seed": 5}}
    return ObjectTaskSubject(load_config("subject.yaml", override=override), load_config("lfd.yaml"), task)


@pytest.fixture(scope="module")
def session(subject):
    return subject.synthesize_task(5)


@pytest.fixture(scope="module")
def bag_path(tmp_path_factory, session, task):
    path = str(tmp_path_factory.mktemp("objects") / "objects.bag")
    scene = CameraScene.from_file(width=160, height=120)
    result = write_object_session(
        session,
        path,
        task["topics"],
        scene,
        load_vision_config(package_config_path("acrl_lfd", "vision.yaml")),
        5,
    )
    assert result["misclassified"] == 0
    return path


def test_the_shipped_task_file_is_valid_and_a_bad_one_is_refused_whole(task):
    check_task(task)
    bad = copy.deepcopy(task)
    bad["objects"]["names"].append("green_cube")
    bad["myo"]["pods"] = 1
    bad["camera"].pop("rate")
    with pytest.raises(ConfigError) as caught:
        check_task(bad, "bad.yaml")
    for words in ("'green_cube' has no posture", "myo.pods", "camera", "rate", "bad.yaml"):
        assert words in str(caught.value)


def test_trials_come_in_blocks_that_show_every_object_once(session):
    objects = session.trial_objects
    assert len(objects) >= 4
    for k in range(0, len(objects) - 2, 3):
        assert sorted(objects[k : k + 3]) == OBJECTS


def test_the_grasp_posture_depends_on_the_object(session, subject, task):
    schedule = subject._schedule_used
    truth = session.session.truth
    f_flex, f_top, _, _ = schedule.fractions
    for i, obj in enumerate(session.trial_objects):
        top = schedule.starts[i] + (f_flex + 0.5 * f_top) * schedule.periods[i]
        if top > truth["time"][-1]:
            break
        k = int(np.searchsorted(truth["time"], top))
        for joint, value in task["objects"]["postures"][obj].items():
            assert truth[joint][k] == pytest.approx(value, abs=0.2), (i, obj, joint)


def test_the_camera_sees_the_object_from_before_the_reach_to_the_end_of_the_return(session, subject, task):
    schedule = subject._schedule_used
    f_flex, f_top, f_ext, _ = schedule.fractions
    t = session.scene_time
    objects = np.array(session.scene_object)
    before = task["objects"]["visible_before"]
    for i, obj in enumerate(session.trial_objects[1:], start=1):
        start, period = schedule.starts[i], schedule.periods[i]
        if start + period > t[-1]:
            break
        assert (
            objects[(t >= start - before + 0.01) & (t < start + (f_flex + f_top + f_ext) * period)] == obj
        ).all()
        rest = (t >= start + (f_flex + f_top + f_ext) * period) & (t < start + period - before)
        assert rest.any() and (objects[rest] == "none").all()
    assert session.scene_approach.min() == 0.0 and session.scene_approach.max() > 0.9


def test_the_myo_reads_the_biceps_and_triceps_on_pods_3_and_8(session, task):
    myo = session.myo
    assert myo.dtype == np.int16 and myo.shape[1] == 8
    assert myo.min() >= -128 and myo.max() <= 127
    assert np.diff(session.myo_time) == pytest.approx(1 / 200.0)
    spread = np.abs(myo).mean(axis=0)
    assert spread[2] > 3 * spread[[0, 1, 3, 4, 5, 6]].max()
    assert spread[7] > 3 * spread[[0, 1, 3, 4, 5, 6]].max()
    # Not saturated: fewer than 1 % of the samples at the int8 limits.
    assert (np.abs(myo[:, [2, 7]]) >= 127).mean() < 0.01


def test_the_bag_holds_every_stream_and_is_readable_by_rosbags(bag_path, session):
    from rosbags.highlevel import AnyReader

    with AnyReader([Path(bag_path)]) as reader:
        assert {c.topic: c.msgtype.replace("/msg/", "/") for c in reader.connections} == TYPES
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/myo_emg"] == len(session.myo_time)
    assert counts["/camera_sim/scene"] == counts["/vision/object"] == len(session.scene_time)
    assert counts["/lfd/targets"] == len(session.session.target_times)
    assert os.path.getsize(bag_path) < 30.0 * 12_000  # about 12 kB a second


def test_predict_learns_over_the_bag_and_writes_its_scores(bag_path, tmp_path, capsys):
    with open(package_config_path("acrl_lfd", "gvf.yaml")) as f:
        config = yaml.safe_load(f)
    config["evaluation"]["window"] = 10.0
    path = tmp_path / "gvf.yaml"
    path.write_text(yaml.safe_dump(config))
    out = tmp_path / "out"
    code = predict.main(
        [
            bag_path,
            "--config",
            str(path),
            "--without",
            "object",
            "--out",
            str(out),
            "--save-weights",
            str(tmp_path / "w"),
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "wrist_rotation/no_object" in text and "accurate after" in text
    for name in ("metrics.json", "trace.npz", "nrmse.png", "gvf_wrist_rotation.png", "gvf_hand.png"):
        assert (out / name).is_file(), name
    trace = np.load(out / "trace.npz")
    assert trace["predictions"].shape[1] == 6 and np.isfinite(trace["predictions"]).all()
    assert set(np.unique(trace["signal_object"])) == {0.0, 1.0, 2.0, 3.0}
    assert (tmp_path / "w.npz").is_file() and (tmp_path / "w.json").is_file()
    assert predict.main([str(tmp_path / "missing.bag"), "--config", str(path)]) == 2
