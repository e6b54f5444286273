"""Recording topics and reading trigno diagnostics, for the trigno rostests."""

from __future__ import annotations

import rospy

from bento_common.waiting import Inbox


def record(topic: str, msg_type) -> Inbox:
    """Every message of a topic from now on, in an Inbox (kept alive by the subscriber it holds)."""
    inbox = Inbox()
    inbox.subscriber = rospy.Subscriber(topic, msg_type, inbox, queue_size=1000)
    return inbox


def _values(status) -> tuple:
    return status.level, status.message, {kv.key: kv.value for kv in status.values}


def trigno_status(diagnostics: Inbox, after: float = 0.0):
    """The newest trigno DiagnosticStatus stamped after `after`: (level, message, {key: value}) or None."""
    for array in reversed(diagnostics.items()):
        if array.header.stamp.to_sec() <= after:
            return None
        for status in array.status:
            if status.name.startswith("trigno"):
                return _values(status)
    return None


def trigno_statuses(diagnostics: Inbox, after: float) -> list:
    """Every trigno DiagnosticStatus stamped after `after`, oldest first, as (level, message, values)."""
    return [
        _values(status)
        for array in diagnostics.items()
        if array.header.stamp.to_sec() > after
        for status in array.status
        if status.name.startswith("trigno")
    ]
