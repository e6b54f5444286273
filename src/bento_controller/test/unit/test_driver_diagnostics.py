"""The driver's diagnostics severity rules, on snapshots built by hand (no bus, no ROS)."""

from __future__ import annotations

import os

import pytest

from bento_common.diagnostics import ERROR, OK, WARN
from bento_controller.config import load_arm_config
from bento_controller.driver.bus_state import BusSnapshot, ServoState
from bento_controller.driver.diagnostics import ALARM_CLEARING, driver_statuses

ARM = load_arm_config(os.path.join(os.path.dirname(__file__), "..", "..", "config", "bento_arm.yaml"))


def servo(**state) -> ServoState:
    defaults = dict(name="hand", id=5, temperature=40.0, stale=False, position=2048, goal_position=2048)
    return ServoState(**{**defaults, **state})


def snapshot(*servos: ServoState, **state) -> BusSnapshot:
    defaults = dict(stamp=0.0, servos=list(servos), connected=True, loop_rate=ARM.bus.loop_rate, cycles=10,
                    reconnects=0, rejected=0, last_rejection="", watchdog_expiries=0, port="/dev/bento_arm",
                    protocol=1.0, shutdown="hold")
    return BusSnapshot(**{**defaults, **state})


@pytest.mark.parametrize("state, level, message", [
    ({}, OK, "OK"),
    ({"temperature": 65.0}, WARN, "temperature 65 C"),
    ({"stale": True}, WARN, "no fresh reading (timeout or corrupt reply)"),
    ({"temperature": 80.0}, ERROR, "temperature 80 C"),
    ({"temperature": 80.0, "stale": True}, ERROR, "temperature 80 C"),  # the worse reason wins
    ({"alarm": True, "alarm_reasons": ("overload",), "temperature": 70.0}, ERROR,
     "alarm: overload" + ALARM_CLEARING),
])
def test_servo_levels(state, level: int, message: str) -> None:
    status = driver_statuses(snapshot(servo(**state)), ARM)[1]
    assert (status.name, status.level, status.message) == ("bento_controller: hand", level, message)
    assert status.hardware_id == "/dev/bento_arm id 5"


@pytest.mark.parametrize("state, level, message", [
    ({}, OK, "200 Hz"),
    ({"loop_rate": 99.0}, WARN, "bus loop at 99 Hz"),
    ({"connected": False, "last_error": "port lost: gone"}, ERROR, "port lost: gone"),
    ({"connected": False}, ERROR, "disconnected"),
])
def test_bus_levels(state, level: int, message: str) -> None:
    status = driver_statuses(snapshot(**state), ARM)[0]
    assert (status.name, status.level, status.message) == ("bento_controller: bus", level, message)


def test_values_carry_the_error_names_of_the_protocol() -> None:
    p1 = dict(driver_statuses(snapshot(servo(error=0x20)), ARM)[1].values)
    p2 = dict(driver_statuses(snapshot(servo(error=0x20), protocol=2.0), ARM)[1].values)
    assert p1["errors"] == "overload" and p2["errors"] == "overload"
    assert p1["goal [ticks]"] == "2048" and p1["load"] == "+0.000"
    assert dict(driver_statuses(snapshot(servo()), ARM)[0].values)["shutdown behaviour"] == "hold"


def test_control_loop_stalls_are_counted() -> None:
    values = dict(driver_statuses(snapshot(stalls=2, last_stall=13.04, longest_stall=13.04), ARM)[0].values)
    assert (values["control loop stalls"], values["last stall [s]"], values["longest stall [s]"]) == \
        ("2", "13.04", "13.04")
