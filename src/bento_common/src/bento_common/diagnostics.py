"""Diagnostics built the same way by every driver: severity rules in the core, one message shape.

A driver's core decides each status (name, level, message, key/values) as plain data, where pytest
can reach the rules; its node only converts the list to ``diagnostic_msgs/DiagnosticArray`` with
``to_diagnostic_array`` and publishes it. The levels are those of ``diagnostic_msgs/DiagnosticStatus``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence

OK, WARN, ERROR, STALE = 0, 1, 2, 3
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}


@dataclass
class Status:
    """One diagnostics entry: what ``rqt_runtime_monitor`` shows as one line."""

    name: str
    level: int = OK
    message: str = "OK"
    hardware_id: str = ""
    values: list[tuple[str, str]] = field(default_factory=list)

    def set(self, level: int, message: str) -> Status:
        self.level, self.message = level, message
        return self

    def add(self, key: str, value: Any) -> Status:
        self.values.append((key, value if isinstance(value, str) else _text(value)))
        return self

    def escalate(self, level: int, message: str) -> Status:
        """Raise the level to ``level`` (never lower it); the worst reason names the status."""
        if level > self.level:
            self.level, self.message = level, message
        return self


def _text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def worst(statuses: Iterable[Status]) -> int:
    return max((s.level for s in statuses), default=OK)


def to_diagnostic_array(statuses: Sequence[Status], stamp: Any) -> Any:
    """A ``diagnostic_msgs/DiagnosticArray`` stamped ``stamp`` (a rospy.Time), for a node to publish."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    array = DiagnosticArray()
    array.header.stamp = stamp
    array.status = [
        DiagnosticStatus(level=s.level, name=s.name, message=s.message, hardware_id=s.hardware_id,
                         values=[KeyValue(key=k, value=v) for k, v in s.values])
        for s in statuses
    ]
    return array
