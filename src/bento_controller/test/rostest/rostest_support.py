"""What the bento_controller rostests share: waiting for a condition, and the latest message of a topic.

Every wait polls a condition against a deadline instead of sleeping a fixed time, so a test is fast
on an idle machine and still passes on a loaded one; the deadlines are generous for that reason.
"""

from __future__ import annotations

import threading
import time
from typing import Callable

import rospy

TIMEOUT = 30.0  # [s] longer than any descheduling seen on a loaded 2-core machine
POLL_PERIOD = 0.02  # [s]


def wait_for(condition: Callable[[], object], timeout: float = TIMEOUT) -> bool:
    """Whether ``condition()`` became true before ``timeout`` [s] (or ROS shut down)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if condition():
            return True
        time.sleep(POLL_PERIOD)
    return bool(condition())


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
