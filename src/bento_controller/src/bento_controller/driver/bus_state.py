"""What the bus knows of each servo, and how one state-read reply becomes it.

:class:`ServoState` is one servo as last read, in raw and joint units; :class:`BusSnapshot` is what
the node publishes, copied out of the bus thread in one piece. The decoding of a reply and the
alarm rule live here, beside the state they fill in, so the bus loop only sequences them.
"""

from __future__ import annotations

from dataclasses import dataclass

from bento_controller import control_table as ct
from bento_controller.config import JointConfig
from bento_controller.servo_errors import (
    P1_ALARM_BITS,
    P2_ERROR_ALERT,
    describe_hardware_error,
    describe_p1_error,
)
from bento_controller.units import load_fraction, ticks_to_rad, units_to_speed


@dataclass
class ServoState:
    """One servo as last read, in raw and joint units."""

    name: str
    id: int
    model_number: int = 0
    position: int | None = None  # [ticks]
    speed: int = 0  # [raw, signed]
    load: float = 0.0  # [fraction, joint direction]
    voltage: float = 0.0  # [V]
    temperature: float = 0.0  # [degC]
    error: int = 0  # P1 status error bits; P2 Hardware Error Status
    torque_limit: int = ct.P1_MAX_TORQUE_LIMIT
    torque_enabled: bool = False
    moving: bool = False
    goal_position: int | None = None
    goal_speed: int = 0
    angle: float = 0.0  # [rad]
    velocity: float = 0.0  # [rad/s]
    alarm: bool = False
    alarm_reasons: tuple[str, ...] = ()
    stale: bool = True
    timeouts: int = 0
    corrupt: int = 0
    reached: bool = False
    mode: str = "HOLD"
    alert: bool = False  # Protocol 2.0 status alert bit: Hardware Error Status has the reason

    @property
    def comm_errors(self) -> int:
        return self.timeouts + self.corrupt

    def mark_failed(self, corrupt: bool) -> None:
        """No usable reply this cycle: a corrupt one, or none at all (a timeout)."""
        self.stale = True
        if corrupt:
            self.corrupt += 1
        else:
            self.timeouts += 1

    def decode(self, table: ct.ControlTable, joint: JointConfig, block: bytes, status_error: int,
               speed_unit: float) -> None:
        """Fill in this servo from its state block and the status packet's error byte."""
        raw = table.decode_state(block)
        p1 = table.protocol == ct.PROTOCOL_1
        self.position = raw["present_position"] & 0xFFFF if p1 else ct.to_signed(raw["present_position"], 32)
        self.speed = table.decode_speed(raw["present_speed"])
        self.load = load_fraction(table, raw["present_load"], joint.direction)
        self.voltage = raw["present_voltage"] * ct.VOLTAGE_UNIT_V
        self.temperature = float(raw["present_temperature"])
        self.angle = ticks_to_rad(self.position, joint.direction, joint.offset)
        self.velocity = units_to_speed(self.speed, speed_unit, joint.direction)
        if p1:
            self.torque_limit = raw["torque_limit"]
            self.error = status_error
            self.moving = self.speed != 0
        else:
            self.moving = bool(raw["moving"])
            if not status_error & P2_ERROR_ALERT:
                self.error = 0
            self.torque_limit = 0 if status_error & P2_ERROR_ALERT else ct.P1_MAX_TORQUE_LIMIT
            self.alert = bool(status_error & P2_ERROR_ALERT)
        self.stale = False

    def alarm_causes(self, protocol: float) -> list[str]:
        """Why the servo is in alarm now (empty: it is not), from its last reading."""
        if protocol == ct.PROTOCOL_1:
            reasons = describe_p1_error(self.error & P1_ALARM_BITS)
            if self.torque_limit == 0:
                reasons.append("alarm shutdown (Torque Limit 0)")
            return reasons
        reasons = describe_hardware_error(self.error)
        if self.alert and not reasons:
            reasons = ["hardware alert"]
        return reasons


@dataclass
class BusSnapshot:
    """Everything the node publishes, copied out of the bus thread in one piece."""

    stamp: float  # wall-clock time of the state read [s since the epoch]
    servos: list[ServoState]
    connected: bool
    loop_rate: float  # measured full cycles per second
    cycles: int
    reconnects: int
    rejected: int
    last_rejection: str
    watchdog_expiries: int
    port: str
    protocol: float
    shutdown: str
    last_error: str = ""
    stalls: int = 0  # bus-cycle gaps longer than the velocity horizon
    last_stall: float = 0.0  # [s]
    longest_stall: float = 0.0  # [s]
