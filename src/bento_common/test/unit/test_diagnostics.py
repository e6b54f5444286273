"""Statuses are plain data with escalation; the message conversion is checked where ROS is present."""

from __future__ import annotations

import pytest

from bento_common.diagnostics import ERROR, OK, WARN, Status, worst


def test_escalation_keeps_the_worst_reason():
    status = Status("bus", hardware_id="/dev/ttyUSB0")
    status.escalate(WARN, "slow").escalate(OK, "fine").escalate(ERROR, "gone").escalate(WARN, "slow again")
    assert (status.level, status.message) == (ERROR, "gone")
    assert worst([Status("a"), status]) == ERROR
    assert worst([]) == OK


def test_values_are_text():
    status = Status("bus").add("rate", 199.87654321).add("port", "/dev/x").add("errors", 3)
    assert status.values == [("rate", "199.877"), ("port", "/dev/x"), ("errors", "3")]


@pytest.mark.ros
def test_conversion_to_a_diagnostic_array():
    genpy = pytest.importorskip("genpy")
    from bento_common.diagnostics import to_diagnostic_array

    array = to_diagnostic_array([Status("bus", WARN, "slow", "hw", [("k", "v")])], genpy.Time(5, 0))
    assert array.header.stamp.secs == 5
    (status,) = array.status
    assert (status.level, status.name, status.message, status.hardware_id) == (WARN, "bus", "slow", "hw")
    assert [(kv.key, kv.value) for kv in status.values] == [("k", "v")]
