"""Recording topics and reading trigno diagnostics, for the trigno rostests."""

from __future__ import annotations

import rospy
from diagnostic_msgs.msg import DiagnosticArray

from bento_common.waiting import Inbox, wait_for
from delsys_trigno.msg import EmgBatch
from delsys_trigno.srv import Query


def record(topic: str, msg_type) -> Inbox:
    """Every message of a topic from now on, in an Inbox (kept alive by the subscriber it holds)."""
    inbox = Inbox()
    inbox.subscriber = rospy.Subscriber(topic, msg_type, inbox, queue_size=1000)
    return inbox


def attach(sim_service: str, sim_type, batches: int) -> tuple:
    """Records /trigno/emg and /diagnostics, then waits until the node and the emulator serve and
    `batches` EMG batches came, so that a test starts on a streaming node.

    Returns (emg inbox, diagnostics inbox, the node's ~query proxy, the emulator service's proxy)."""
    emg = record("/trigno/emg", EmgBatch)
    diagnostics = record("/diagnostics", DiagnosticArray)
    rospy.wait_for_service("/trigno/query", timeout=60.0)
    rospy.wait_for_service(sim_service, timeout=60.0)
    query = rospy.ServiceProxy("/trigno/query", Query)
    sim = rospy.ServiceProxy(sim_service, sim_type)
    wait_for(lambda: len(emg.items()) >= batches, f"{batches} EMG batches", 60.0)
    return emg, diagnostics, query, sim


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
