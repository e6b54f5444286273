"""Writing a three-object session as a bag: the Myo's EMG, the arm, the targets, and the camera.

The camera is recorded as its scene states (which object is in view and how near), from which
``camera_sim`` renders frames on playback, and as the vision node's answer for each of them: every
scene state is rendered (at the task's camera size) and classified by the same
:class:`~acrl_lfd.vision.objects.ObjectDetector` the node runs. Frames themselves are not stored, which
keeps a ten-minute session to a few MB.
"""

from __future__ import annotations

import os
from typing import Mapping, Sequence

import numpy as np

from acrl_lfd.config import load_config
from acrl_lfd.emulator.camera import CameraScene
from acrl_lfd.messages import message_class
from acrl_lfd.subject.object_task import ObjectSession, ObjectTaskSubject
from acrl_lfd.subject.recording import joint_state_messages, stamp, write_streams
from acrl_lfd.vision.config import VisionConfig
from acrl_lfd.vision.objects import ObjectDetector


def write_object_session(
    task_session: ObjectSession,
    path: str,
    topics: Mapping[str, str],
    scene: CameraScene,
    vision: VisionConfig,
    seed: int,
    compression: str = "bz2",
) -> dict:
    """Write the session; returns messages per topic and how the recorded vision answers did."""
    session = task_session.session
    t0 = session.start_time
    emg_array = message_class("myo_ros/EmgArray")
    scene_state = message_class("acrl_lfd/SceneState")
    vision_object = message_class("acrl_lfd/VisionObject")
    myo = []
    for k, (t, row) in enumerate(zip(task_session.myo_time, task_session.myo)):
        msg = emg_array(data=row.tolist(), moving=0)
        msg.header.seq, msg.header.stamp, msg.header.frame_id = k, stamp(t0 + float(t)), "myo"
        myo.append((t0 + float(t), msg))
    joints = joint_state_messages(session.joint_state_times, list(session.joint_names),
                                  session.joint_positions, session.joint_velocities, t0)
    targets = joint_state_messages(session.target_times, list(session.target_names), session.targets, None,
                                   t0)

    detector = ObjectDetector(vision)
    ids = {name: vision.id_of(name) for name in (*vision.names, "none")}
    rng = np.random.default_rng([seed, 5])
    wrong = 0
    scenes, answers = [], []
    for k, (t, name, approach) in enumerate(
        zip(task_session.scene_time, task_session.scene_object, task_session.scene_approach)
    ):
        state = scene_state(object=name, id=ids[name], approach=float(approach))
        state.header.seq, state.header.stamp, state.header.frame_id = k, stamp(t0 + float(t)), "camera"
        scenes.append((t0 + float(t), state))
        detection = detector.detect(scene.render(name, float(approach), rng), "rgb8")
        wrong += detection.object != name
        answer = vision_object(
            object=detection.object,
            id=detection.id,
            name=detection.names,
            fraction=[float(f) for f in detection.fractions],
        )
        answer.header = state.header
        answers.append((t0 + float(t), answer))
    counts = write_streams(path, [(topics["myo_emg"], myo), (topics["joint_states"], joints),
                                  (topics["targets"], targets), (topics["scene"], scenes),
                                  (topics["vision"], answers)], compression)
    return {"counts": counts, "frames": len(task_session.scene_time), "misclassified": wrong}


def task_sessions(task: Mapping, task_path: str, vision: VisionConfig, names: Sequence[str] | None) -> list:
    """The sessions of ``task`` to write (``names``, or all), once the task and ``vision`` fit together."""
    missing = [n for n in task["objects"]["names"] if n not in vision.names]
    if missing:
        raise ValueError(f"the vision configuration has no {', '.join(missing)}")
    names = list(names or task["sessions"])
    unknown = [n for n in names if n not in task["sessions"]]
    if unknown:
        raise ValueError(f"no session {', '.join(unknown)} in {task_path}")
    return names


def synthesize_object_session(task: Mapping, name: str, lfd: Mapping, vision: VisionConfig, out_dir: str,
                              duration: float | None = None, seed: int | None = None,
                              compression: str = "bz2") -> tuple:
    """Session ``name`` of the task (its length and seed, or these), synthesized and written as
    ``out_dir/objects_<name>.bag``: (path, the session, what :func:`write_object_session` returns)."""
    spec = task["sessions"][name]
    duration = float(duration if duration is not None else spec["duration"])
    seed = int(seed if seed is not None else spec["seed"])
    override = {
        **task["subject"],
        "session": {**task["subject"].get("session", {}), "duration": duration, "seed": seed},
    }
    subject = ObjectTaskSubject(load_config("subject.yaml", override=override), lfd, task)
    session = subject.synthesize_task(seed)
    camera = task["camera"]
    scene = CameraScene.from_file(width=int(camera["width"]), height=int(camera["height"]))
    out = os.path.join(out_dir, f"objects_{name}.bag")
    return out, session, write_object_session(session, out, task["topics"], scene, vision, seed, compression)
