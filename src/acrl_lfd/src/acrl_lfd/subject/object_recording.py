"""Writing a three-object session as a bag: the Myo's EMG, the arm, the targets, and the camera.

The camera is recorded as its scene states (which object is in view and how near), from which
``camera_sim`` renders frames on playback, and as the vision node's answer for each of them: every
scene state is rendered (at the task's camera size) and classified by the same
:class:`~acrl_lfd.vision.objects.ObjectDetector` the node runs. Frames themselves are not stored, which
keeps a ten-minute session to a few MB.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from acrl_lfd.emulator.camera import CameraScene
from acrl_lfd.messages import message_class
from acrl_lfd.subject.object_task import ObjectSession
from acrl_lfd.vision.config import VisionConfig
from acrl_lfd.vision.objects import ObjectDetector
from bento_common.files import atomic_output


def _stamp(seconds: float) -> Any:
    import genpy

    return genpy.Time.from_sec(seconds)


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
    import rosbag

    session = task_session.session
    t0 = session.start_time
    joint_state = message_class("sensor_msgs/JointState")
    emg_array = message_class("myo_ros/EmgArray")
    scene_state = message_class("acrl_lfd/SceneState")
    vision_object = message_class("acrl_lfd/VisionObject")
    records: list = []  # (time, order, topic, message)

    for k, (t, row) in enumerate(zip(task_session.myo_time, task_session.myo)):
        msg = emg_array(data=row.tolist(), moving=0)
        msg.header.seq, msg.header.stamp, msg.header.frame_id = k, _stamp(t0 + float(t)), "myo"
        records.append((t0 + float(t), 0, topics["myo_emg"], msg))

    def joint_states(
        topic: str, times: np.ndarray, names: list, positions: np.ndarray, velocities, order: int
    ):
        for k in range(times.size):
            msg = joint_state(
                name=list(names),
                position=positions[k].tolist(),
                velocity=[] if velocities is None else velocities[k].tolist(),
            )
            msg.header.seq, msg.header.stamp = k, _stamp(t0 + float(times[k]))
            records.append((t0 + float(times[k]), order, topic, msg))

    joint_states(
        topics["joint_states"],
        session.joint_state_times,
        list(session.joint_names),
        session.joint_positions,
        session.joint_velocities,
        1,
    )
    joint_states(
        topics["targets"], session.target_times, list(session.target_names), session.targets, None, 2
    )

    detector = ObjectDetector(vision)
    ids = {name: vision.id_of(name) for name in (*vision.names, "none")}
    rng = np.random.default_rng([seed, 5])
    wrong = 0
    for k, (t, name, approach) in enumerate(
        zip(task_session.scene_time, task_session.scene_object, task_session.scene_approach)
    ):
        stamp = _stamp(t0 + float(t))
        state = scene_state(object=name, id=ids[name], approach=float(approach))
        state.header.seq, state.header.stamp, state.header.frame_id = k, stamp, "camera"
        records.append((t0 + float(t), 3, topics["scene"], state))
        detection = detector.detect(scene.render(name, float(approach), rng), "rgb8")
        wrong += detection.object != name
        answer = vision_object(
            object=detection.object,
            id=detection.id,
            name=detection.names,
            fraction=[float(f) for f in detection.fractions],
        )
        answer.header = state.header
        records.append((t0 + float(t), 4, topics["vision"], answer))

    records.sort(key=lambda r: (r[0], r[1]))
    counts: dict = {}
    with atomic_output(path, ".bag") as partial, rosbag.Bag(partial, "w", compression=compression) as bag:
        for when, _, topic, msg in records:
            bag.write(topic, msg, _stamp(when))
            counts[topic] = counts.get(topic, 0) + 1
    return {"counts": counts, "frames": len(task_session.scene_time), "misclassified": wrong}
