"""The demonstration mapping: the training arm's glove and wrist IMU give the learned joints' targets.

The thesis's mapping, in the arm's joint frame (0 rad at servo tick 2048):

* wrist rotation = 2 pi - roll of the training wrist, as a servo angle, shifted into the joint frame;
* wrist flexion = the glove's wrist pitch;
* hand = finger flexion: the mean flexion of the finger joints, scaled from open to closed onto the
  hand's open and closed angles.

The virtual subject publishes ``/lfd/targets`` through this mapping, and the dataset falls back on it for
a bag recorded without ``/lfd/targets``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

TWO_PI = 2.0 * math.pi


def quaternion_roll(quaternions: np.ndarray) -> np.ndarray:
    """Roll about the sensor's x axis (along the forearm) in [0, 2 pi) from (N x 4) w, x, y, z rows."""
    q = np.asarray(quaternions, dtype=np.float64)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    return np.mod(roll, TWO_PI)


def roll_quaternion(roll: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """(N x 4) w, x, y, z quaternions of Z-Y-X (yaw, pitch, roll) Euler angles [rad]."""
    cr, sr = np.cos(0.5 * roll), np.sin(0.5 * roll)
    cp, sp = np.cos(0.5 * pitch), np.sin(0.5 * pitch)
    cy, sy = np.cos(0.5 * yaw), np.sin(0.5 * yaw)
    return np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )


class DemonstrationMapping:
    """Target angles of wrist_rotation, wrist_flexion and hand from glove angles and wrist roll."""

    JOINTS = ("wrist_rotation", "wrist_flexion", "hand")

    def __init__(self, config: Mapping[str, Any]) -> None:
        """From lfd.yaml's ``demonstration`` section (checked by its schema when the file was loaded)."""
        self.servo_center = float(config["servo_center_angle"])
        self.imu_sensor = int(config["imu_sensor"])
        self.pitch_joint = str(config["wrist_pitch_joint"])
        self.pitch_sign = float(config["wrist_pitch_sign"])
        self.finger_joints = [str(f) for f in config["finger_joints"]]
        self.flexion_open = float(config["finger_flexion_open"])
        self.flexion_closed = float(config["finger_flexion_closed"])
        self.hand_open = float(config["hand_open"])
        self.hand_closed = float(config["hand_closed"])

    def wrist_rotation(self, roll: np.ndarray) -> np.ndarray:
        """2 pi - roll as a servo angle, in the joint frame."""
        return TWO_PI - np.asarray(roll, dtype=np.float64) - self.servo_center

    def roll_for(self, wrist_rotation: np.ndarray) -> np.ndarray:
        """The wrist roll that gives ``wrist_rotation`` (the inverse of :meth:`wrist_rotation`)."""
        return np.mod(TWO_PI - self.servo_center - np.asarray(wrist_rotation, dtype=np.float64), TWO_PI)

    def wrist_flexion(self, pitch: np.ndarray) -> np.ndarray:
        return self.pitch_sign * np.asarray(pitch, dtype=np.float64)

    def closure(self, finger_flexion: np.ndarray) -> np.ndarray:
        """Hand closure in [0, 1] from the mean finger flexion [rad]."""
        span = self.flexion_closed - self.flexion_open
        return np.clip((np.asarray(finger_flexion) - self.flexion_open) / span, 0.0, 1.0)

    def hand(self, finger_flexion: np.ndarray) -> np.ndarray:
        return self.hand_open + (self.hand_closed - self.hand_open) * self.closure(finger_flexion)

    def columns(self, glove_names: Sequence[str]) -> dict[str, Any]:
        """Column indices of the pitch and finger joints in a glove message's name list."""
        names = list(glove_names)
        needed = [self.pitch_joint, *self.finger_joints]
        missing = [n for n in needed if n not in names]
        if missing:
            raise ValueError(f"glove joint states lack {missing}")
        return {
            "pitch": names.index(self.pitch_joint),
            "fingers": [names.index(n) for n in self.finger_joints],
        }

    def targets(self, glove: np.ndarray, roll: np.ndarray, glove_names: Sequence[str]) -> np.ndarray:
        """(N x 3) targets of wrist_rotation, wrist_flexion, hand from (N x glove joints) and (N,) roll."""
        glove = np.atleast_2d(np.asarray(glove, dtype=np.float64))
        cols = self.columns(glove_names)
        return np.stack(
            [
                self.wrist_rotation(roll),
                self.wrist_flexion(glove[:, cols["pitch"]]),
                self.hand(glove[:, cols["fingers"]].mean(axis=1)),
            ],
            axis=-1,
        )
