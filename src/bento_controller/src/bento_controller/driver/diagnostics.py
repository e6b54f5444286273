"""The driver's /diagnostics: one status for the bus and one per servo, with their severity rules.

Per servo: ERROR for an alarm or a temperature at or above ``temperature_error``; WARN for a stale
reading (a timeout or a corrupt reply) or a temperature at or above ``temperature_warn``. The bus:
ERROR while disconnected, WARN while its loop runs at less than half its configured rate. The node
only converts these statuses to a ``DiagnosticArray``.
"""

from __future__ import annotations

from bento_common.diagnostics import ERROR, OK, WARN, Status
from bento_controller import control_table, servo_errors
from bento_controller.config import ArmConfig
from bento_controller.driver.bus_state import BusSnapshot, ServoState

PREFIX = "bento_controller: "
# How a latched joint comes back, in every alarm report (the servo keeps a shutdown until told).
ALARM_CLEARING = "; once the cause is gone, ~torque_enable true clears it"
# Below this fraction of the configured loop rate the bus is reported slow.
SLOW_LOOP_FRACTION = 0.5


def servo_level(servo: ServoState, arm: ArmConfig) -> tuple[int, str]:
    """The worst thing about one servo, as (level, message)."""
    if servo.alarm:
        return ERROR, "alarm: " + ", ".join(servo.alarm_reasons) + ALARM_CLEARING
    if servo.temperature >= arm.bus.temperature_error:
        return ERROR, f"temperature {servo.temperature:.0f} C"
    if servo.stale:
        return WARN, "no fresh reading (timeout or corrupt reply)"
    if servo.temperature >= arm.bus.temperature_warn:
        return WARN, f"temperature {servo.temperature:.0f} C"
    return OK, "OK"


def bus_level(snap: BusSnapshot, arm: ArmConfig) -> tuple[int, str]:
    if not snap.connected:
        return ERROR, snap.last_error or "disconnected"
    if snap.loop_rate < SLOW_LOOP_FRACTION * arm.bus.loop_rate:
        return WARN, f"bus loop at {snap.loop_rate:.0f} Hz"
    return OK, f"{snap.loop_rate:.0f} Hz"


def error_names(protocol: float, error: int) -> str:
    if protocol == control_table.PROTOCOL_1:
        return ", ".join(servo_errors.describe_p1_error(error)) or "none"
    return ", ".join(servo_errors.describe_hardware_error(error)) or "none"


def bus_status(snap: BusSnapshot, arm: ArmConfig) -> Status:
    status = Status(PREFIX + "bus", *bus_level(snap, arm), hardware_id=snap.port)
    for key, value in (
            ("connected", snap.connected), ("protocol", f"{snap.protocol:.1f}"),
            ("loop rate [Hz]", f"{snap.loop_rate:.1f}"), ("loop rate target [Hz]", arm.bus.loop_rate),
            ("cycles", snap.cycles), ("reconnects", snap.reconnects), ("rejected commands", snap.rejected),
            ("last rejection", snap.last_rejection or "none"), ("watchdog expiries", snap.watchdog_expiries),
            ("control loop stalls", snap.stalls), ("last stall [s]", f"{snap.last_stall:.2f}"),
            ("longest stall [s]", f"{snap.longest_stall:.2f}"),
            ("shutdown behaviour", snap.shutdown)):
        status.add(key, value)
    return status


def servo_status(servo: ServoState, snap: BusSnapshot, arm: ArmConfig) -> Status:
    status = Status(PREFIX + servo.name, *servo_level(servo, arm), hardware_id=f"{snap.port} id {servo.id}")
    for key, value in (
            ("id", servo.id), ("model number", servo.model_number),
            ("temperature [C]", f"{servo.temperature:.0f}"), ("voltage [V]", f"{servo.voltage:.1f}"),
            ("error bits", servo.error), ("errors", error_names(snap.protocol, servo.error)),
            ("alarm", servo.alarm), ("torque limit", servo.torque_limit),
            ("torque enabled", servo.torque_enabled), ("comm timeouts", servo.timeouts),
            ("corrupt replies", servo.corrupt), ("stale", servo.stale),
            ("position [ticks]", servo.position), ("goal [ticks]", servo.goal_position),
            ("mode", servo.mode), ("reached", servo.reached), ("load", f"{servo.load:+.3f}")):
        status.add(key, value)
    return status


def driver_statuses(snap: BusSnapshot, arm: ArmConfig) -> list[Status]:
    """Everything the driver reports on /diagnostics: the bus first, then each servo in bus order."""
    return [bus_status(snap, arm), *(servo_status(servo, snap, arm) for servo in snap.servos)]
