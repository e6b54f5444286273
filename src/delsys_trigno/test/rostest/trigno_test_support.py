"""Shared waiting and recording utilities of the trigno rostests."""

from __future__ import annotations

import threading
import time

import rospy


class Recorder:
    """Keeps every message of a topic, thread-safe."""

    def __init__(self, topic: str, msg_type) -> None:
        self._lock = threading.Lock()
        self.messages: list = []
        self.sub = rospy.Subscriber(topic, msg_type, self._keep, queue_size=1000)

    def _keep(self, msg) -> None:
        with self._lock:
            self.messages.append(msg)

    def snapshot(self) -> list:
        with self._lock:
            return list(self.messages)

    def clear(self) -> None:
        with self._lock:
            self.messages = []


def wait_for(predicate, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")


def trigno_status(diagnostics: Recorder, after: float = 0.0):
    """The newest trigno DiagnosticStatus stamped after `after`: (level, message, {key: value}) or None."""
    for array in reversed(diagnostics.snapshot()):
        if array.header.stamp.to_sec() <= after:
            return None
        for status in array.status:
            if status.name.startswith("trigno"):
                return status.level, status.message, {kv.key: kv.value for kv in status.values}
    return None


def trigno_statuses(diagnostics: Recorder, after: float) -> list:
    """Every trigno DiagnosticStatus stamped after `after`, oldest first, as (level, message, values)."""
    out = []
    for array in diagnostics.snapshot():
        if array.header.stamp.to_sec() > after:
            for status in array.status:
                if status.name.startswith("trigno"):
                    out.append((status.level, status.message, {kv.key: kv.value for kv in status.values}))
    return out
