"""Filled-in examples of every message of the stack's ROS contract.

Every field holds a value other than its default, so a round trip that dropped or reordered a field
would be caught by an equality check.
"""

from __future__ import annotations

import math

import rospy
from std_msgs.msg import Header

from acrl_lfd.msg import EmgFeatures, GvfPredictions, LearnerStep, SceneState, VisionObject
from bento_controller.msg import EmgProcessed, JointCommand, MotorState, MotorStateArray
from delsys_trigno.msg import AuxBatch, EmgBatch
from myo_ros.msg import EmgArray, MyoArm

#: message type name -> the name of the relay node that carries it in message_contract.test
RELAY_NODES = {
    "bento_controller/JointCommand": "relay_joint_command",
    "bento_controller/MotorStateArray": "relay_motor_state_array",
    "bento_controller/EmgProcessed": "relay_emg_processed",
    "delsys_trigno/EmgBatch": "relay_emg_batch",
    "delsys_trigno/AuxBatch": "relay_aux_batch",
    "myo_ros/EmgArray": "relay_emg_array",
    "myo_ros/MyoArm": "relay_myo_arm",
    "acrl_lfd/LearnerStep": "relay_learner_step",
    "acrl_lfd/GvfPredictions": "relay_gvf_predictions",
    "acrl_lfd/EmgFeatures": "relay_emg_features",
    "acrl_lfd/VisionObject": "relay_vision_object",
    "acrl_lfd/SceneState": "relay_scene_state",
}


def _header(seq: int) -> Header:
    return Header(seq=seq, stamp=rospy.Time(1_700_000_000, 123_456_789 + seq), frame_id=f"frame_{seq}")


def sample_messages() -> dict:
    """One filled message per contract type, keyed by the type name."""
    motor = MotorState(
        name="elbow_flexion", id=2, model_number=320, goal_position=2100, position=2090, speed=-37,
        load=-0.25, voltage=12.1, temperature=41.0, error=0x20, torque_limit=1023, torque_enabled=True,
        moving=True, alarm=False, stale=True, comm_errors=3,
    )
    # float32 fields compare equal after a round trip only for values exactly representable in float32.
    emg = [0.0009765625 * (i % 7 - 3) for i in range(27 * 4)]
    return {
        "bento_controller/JointCommand": JointCommand(
            header=_header(1), name=["wrist_rotation", "hand"],
            mode=[JointCommand.VELOCITY, JointCommand.POSITION_VELOCITY],
            position=[0.0, 0.35], velocity=[-1.5, 0.75],
        ),
        "bento_controller/MotorStateArray": MotorStateArray(header=_header(2), motors=[motor, motor]),
        "bento_controller/EmgProcessed": EmgProcessed(
            header=_header(10), name=["biceps_1", "triceps_1"], smoothed=[0.002, 0.0005],
            amplified=[2.0, 0.5], threshold=[0.05, 0.05], maximum=[1.0, 1.2], output=[1.0, 0.391],
        ),
        "delsys_trigno/EmgBatch": EmgBatch(
            header=_header(3), rate=2000.0, first_sample=270, sensor_ids=[1, 2, 3, 4], units="V",
            samples=27, data=emg,
        ),
        "delsys_trigno/AuxBatch": AuxBatch(
            header=_header(4), rate=148.1481, first_sample=20, sensor_ids=[5, 5, 5, 5],
            channel_names=["quat_w", "quat_x", "quat_y", "quat_z"], units=["1", "1", "1", "1"], samples=2,
            data=[1.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5],
        ),
        "myo_ros/EmgArray": EmgArray(header=_header(5), data=[-128, -5, 0, 7, 33, 64, 100, 127], moving=1),
        "myo_ros/MyoArm": MyoArm(header=_header(6), arm=MyoArm.LEFT, xdir=MyoArm.X_TOWARD_ELBOW),
        "acrl_lfd/LearnerStep": LearnerStep(
            header=_header(7), joint="wrist_flexion", state=[0.1, 0.5, 0.25, 0.75], mu=0.3, sigma=0.8,
            action=1.1, reward=-0.2, value=-3.5, td_error=0.05, target=0.4, angle=0.2,
        ),
        "acrl_lfd/GvfPredictions": GvfPredictions(
            header=_header(8), name=["hand_angle"], cumulant=["hand/angle"], gamma=[0.99],
            timescale=[4.0], prediction=[42.0], normalized=[0.42],
        ),
        "acrl_lfd/EmgFeatures": EmgFeatures(
            header=_header(9), name=["biceps_mav", "triceps_mav", "biceps_minus_triceps"],
            value=[0.004, 0.001, 0.003], normalized=[0.4, 0.1, 0.65],
        ),
        "acrl_lfd/VisionObject": VisionObject(
            header=_header(11), object="red_sponge", id=2, name=["blue_ball", "red_sponge", "yellow_ball"],
            fraction=[0.001, 0.125, 0.0],
        ),
        "acrl_lfd/SceneState": SceneState(header=_header(12), object="yellow_ball", id=3, approach=0.75),
    }


def messages_equal(a: object, b: object) -> bool:
    """Field-by-field equality of messages, where arrays may come back as tuples or bytes."""
    if hasattr(a, "__slots__") or hasattr(b, "__slots__"):
        # Bags give back classes generated from the stored definitions: compare type names, not classes.
        if getattr(a, "_type", None) != getattr(b, "_type", None):
            return False
        return all(messages_equal(getattr(a, s), getattr(b, s)) for s in a.__slots__)
    sequence_types = (list, tuple, bytes)
    if isinstance(a, sequence_types) or isinstance(b, sequence_types):
        if not (isinstance(a, sequence_types) and isinstance(b, sequence_types)) or len(a) != len(b):
            return False
        return all(messages_equal(x, y) for x, y in zip(list(a), list(b)))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return a == b
