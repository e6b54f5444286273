"""What the EMG control rostests share: the sensor placement and joint of the shipped preset, a working
activation.

Waiting is bento_common.waiting's: on positive evidence, never for a fixed time.
"""

from __future__ import annotations

import os
import threading

import rospkg
import rospy

from bento_common.waiting import DEFAULT_TIMEOUT as TIMEOUT
from bento_common.waiting import wait_for
from bento_teleop.mapping.emg_config import load_mapping

__all__ = ["ACTIVE", "BICEPS", "ELBOW", "TIMEOUT", "TRICEPS", "Latest", "wait_for"]
# The launch files run bento_trigno with the shipped preset: its first group is the elbow's.
PRESET = os.path.join(rospkg.RosPack().get_path("bento_teleop"), "config", "bento_trigno.yaml")
_MAPPING = load_mapping(PRESET)
_ELBOW_GROUP = _MAPPING.groups[0]
ELBOW = _ELBOW_GROUP.joints[0].name
BICEPS = tuple(_MAPPING.channels[i].sensor for i in _ELBOW_GROUP.positive)
TRICEPS = tuple(_MAPPING.channels[i].sensor for i in _ELBOW_GROUP.negative)
# Emulated EMG RMS is 3 mV x activation; its mean absolute value ~0.8 RMS. At 0.2 the amplified
# biceps signal is ~0.48 against the shipped preset's threshold 0.05 and max 1.0: a mid-range output.
ACTIVE = 0.2


class Latest:
    """The newest messages of a topic, thread-safe."""

    def __init__(self, topic: str, msg_type, keep: int = 400) -> None:
        self.lock = threading.Lock()
        self.keep = keep
        self.messages: list = []
        rospy.Subscriber(topic, msg_type, self._keep, queue_size=100)

    def _keep(self, msg) -> None:
        with self.lock:
            self.messages.append(msg)
            del self.messages[: -self.keep]

    def snapshot(self) -> list:
        with self.lock:
            return list(self.messages)

    def newest(self):
        with self.lock:
            return self.messages[-1] if self.messages else None


