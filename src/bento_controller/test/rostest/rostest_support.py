"""What the bento_controller rostests share: the latest message of a topic, with its stamps.

Waiting is bento_common.waiting's: on positive evidence, never for a fixed time.
"""

from __future__ import annotations

import threading
import time

import rospy

from bento_common.waiting import DEFAULT_TIMEOUT as TIMEOUT
from bento_common.waiting import wait_for

__all__ = ["TIMEOUT", "Listener", "wait_for"]


class Listener:
    """The latest message of a topic plus every header stamp and receive time, thread-safe."""

    def __init__(self, topic: str, msg_type, queue_size: int = 50) -> None:
        self.lock = threading.Lock()
        self.latest = None
        self.stamps: list[float] = []
        self.times: list[float] = []
        self.sub = rospy.Subscriber(topic, msg_type, self._on, queue_size=queue_size, tcp_nodelay=True)

    def _on(self, msg) -> None:
        with self.lock:
            self.latest = msg
            self.times.append(time.monotonic())
            header = getattr(msg, "header", None)
            if header is not None:
                self.stamps.append(header.stamp.to_sec())

    def get(self):
        with self.lock:
            return self.latest

    def count(self) -> int:
        with self.lock:
            return len(self.times)

    def stamps_since(self, start: int) -> list[float]:
        """Header stamps of the messages after the first ``start`` ones [s]."""
        with self.lock:
            return self.stamps[start:]
