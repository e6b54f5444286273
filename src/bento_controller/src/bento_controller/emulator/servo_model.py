"""A stateful simulated Dynamixel MX servo: a deterministic motion model on the servo's control-table
memory (:mod:`bento_controller.emulator.servo_memory`, which also refuses what the servo refuses).

Two users share it. The servo-bus emulator answers packets from its control table, and the learning
code uses it as a servo plant: ``SimulatedServo("MX-28", min_position=790, max_position=3328)``,
``set_torque(True)``, ``set_goal(2500, 100)``, then ``advance(dt)`` and ``present_position`` /
``present_speed``. ``advance`` is pure Python with no I/O and no clock: the same calls give the same
state, so a plant model run is reproducible.

What is modelled, per the e-manual:

* joint mode (Protocol 1.0) / position control mode (2.0): the servo moves toward Goal Position at
  the goal speed (Moving Speed, 0.114 rpm/unit; Profile Velocity, 0.229 rpm/unit), where 0 and
  anything above the no-load speed mean the no-load speed; the target is clamped to the angle
  (position) limits, and on 1.0 a Goal Position outside them sets the angle-limit error bit;
* wheel mode (both 1.0 angle limits 0) and velocity control mode (2.0) turn continuously;
* Present Speed / Present Load with the bit-10 direction sign on 1.0, two's complement on 2.0;
* temperature rising with load toward a first-order equilibrium, supply voltage, overload detected
  when the demanded torque exceeds Torque Limit for ``OVERLOAD_TIME_S``;
* alarm shutdown: a condition whose bit is set in Shutdown cuts the output, by Torque Limit := 0 on
  1.0 (write a non-zero Torque Limit to restore it) and by Torque Enable := 0 with Hardware Error
  Status latched on 2.0 (only a reboot clears it).
"""

from __future__ import annotations

import math
from typing import Iterable

from bento_controller.control_table import (
    CENTER_TICK,
    LOAD_UNIT_FRACTION,
    MAX_TICK,
    MIN_TICK,
    P1_MAX_TORQUE_LIMIT,
    P1_SIGN_BIT,
    PROTOCOL_1,
    TICKS_PER_REV,
    ControlTable,
    baud_from_register,
    baud_to_register,
    encode_p1_signed,
    get_table,
)
from bento_controller.emulator.servo_memory import (
    P2_EXTENDED_POSITION_MODE,
    P2_VELOCITY_MODE,
    ControlMemory,
    pack,
)
from bento_controller.servo_errors import (
    ALARMS,
    ERROR_ANGLE_LIMIT,
    ERROR_INPUT_VOLTAGE,
    ERROR_OVERHEATING,
    ERROR_OVERLOAD,
    P2_ERROR_ALERT,
)

# Plant-model constants (not e-manual facts: chosen so readings look like a lightly loaded arm).
FRICTION_LOAD = 0.08  # load fraction needed to move at all
SPEED_LOAD = 0.12  # extra load fraction at the no-load speed
OVERLOAD_TIME_S = 1.0  # demanded torque above Torque Limit for this long latches an overload
AMBIENT_TEMPERATURE_C = 30.0
FULL_LOAD_HEATING_C = 60.0  # equilibrium rise above ambient at 100 % load
THERMAL_TIME_CONSTANT_S = 120.0
SUPPLY_VOLTAGE_V = 12.0


class SimulatedServo:
    """One MX servo on Protocol 1.0 or MX(2.0) firmware on Protocol 2.0.

    ``min_position``/``max_position`` [ticks] are written to the EEPROM angle (position) limits, as
    the Bento Arm assembly sets them; ``position`` [ticks] is where the horn starts (default: the
    centre tick clamped into the limits). ``return_delay_us`` defaults to the factory 500 us.
    """

    def __init__(
        self,
        model: str,
        servo_id: int = 1,
        protocol: object = PROTOCOL_1,
        min_position: int = MIN_TICK,
        max_position: int = MAX_TICK,
        position: float | None = None,
        return_delay_us: int | None = None,
        baud: int | None = None,
        supply_voltage: float = SUPPLY_VOLTAGE_V,
        ambient_temperature: float = AMBIENT_TEMPERATURE_C,
    ):
        self.table: ControlTable = get_table(model, protocol)
        self.protocol = self.table.protocol
        self.model = self.table.model
        if not MIN_TICK <= min_position <= max_position <= MAX_TICK:
            raise ValueError(f"position limits {min_position}..{max_position} are not inside 0..4095")
        self.registers = ControlMemory(self.table)
        self.memory = self.registers.data
        self._get, self._set = self.registers.get, self.registers.set
        self.ambient_temperature = float(ambient_temperature)
        self.nominal_voltage = float(supply_voltage)
        self.supply_voltage = float(supply_voltage)
        self.temperature = float(ambient_temperature)
        self.external_load = 0.0
        self.forced_alarms: set[str] = set()  # ALARMS kinds held on by fault injection
        self._overload_pending = False
        self._overload_latched = False
        self._overload_timer = 0.0
        self._tick_ms = 0.0
        self._speed_raw = 0.0
        self._load = 0.0
        self.registers.reset()
        self._set("id", servo_id)
        self._set("min_position_limit", min_position)
        self._set("max_position_limit", max_position)
        if return_delay_us is not None:
            self._set("return_delay_time", int(return_delay_us) // 2)
        if baud is not None:
            self._set("baud_rate", baud_to_register(self.protocol, baud))
        start = CENTER_TICK if position is None else position
        self.position = float(min(max(start, min_position), max_position))
        self._set("goal_position", round(self.position))
        self._refresh()

    # ------------------------------------------------------------------ plant API
    @property
    def id(self) -> int:
        return self._get("id")

    @property
    def present_position(self) -> int:
        """Present Position [ticks], as the servo reports it."""
        return round(self.position)

    @property
    def present_speed(self) -> int:
        """Signed present speed [raw units; positive = counter-clockwise = increasing ticks]."""
        return round(self._speed_raw)

    @property
    def load(self) -> float:
        """Signed present load as a fraction of full torque."""
        return self._load

    @property
    def torque_enabled(self) -> bool:
        return bool(self._get("torque_enable"))

    @property
    def moving(self) -> bool:
        return bool(self._get("moving"))

    @property
    def goal_position(self) -> int:
        return self._get("goal_position")

    @property
    def goal_speed(self) -> int:
        return self._get("goal_speed")

    @property
    def return_delay_s(self) -> float:
        return self._get("return_delay_time") * 2e-6

    def set_torque(self, enabled: bool) -> None:
        """Torque Enable, as a WRITE would set it (refused after a 2.0 shutdown until a reboot)."""
        self.write(self.table.address("torque_enable"), bytes([1 if enabled else 0]))

    def set_goal(self, position: int, speed: int | None = None) -> None:
        """Goal Position [ticks] and, if given, goal speed [Moving Speed / Profile Velocity units]."""
        reg = self.table["goal_position"]
        self.write(reg.address, pack(reg, int(position)))
        if speed is not None:
            reg = self.table["goal_speed"]
            self.write(reg.address, pack(reg, int(speed)))

    def advance(self, dt: float) -> None:
        """Move the simulated servo ``dt`` seconds forward (ValueError for a negative or non-finite dt)."""
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ValueError(f"advance needs a finite dt >= 0 s, got {dt!r}")
        if dt == 0.0:
            return
        self._tick_ms = (self._tick_ms + dt * 1000.0) % 32768.0
        self._check_alarms(dt)
        output_on = self._output_on()
        start = self.position
        moved = 0.0
        if output_on and self._continuous_mode():
            moved = self._target_velocity_ticks() * dt
            self.position = start + moved
            if self.protocol == PROTOCOL_1:
                self.position %= TICKS_PER_REV
        elif output_on:
            target = self._clamped_target()
            step = min(abs(target - start), abs(self._target_velocity_ticks()) * dt)
            self.position = start + math.copysign(step, target - start)
            moved = self.position - start
        ticks_per_s = moved / dt
        self._speed_raw = ticks_per_s * 60.0 / TICKS_PER_REV / self.table.speed_unit_rpm
        self._update_load(output_on, ticks_per_s)
        self._update_temperature(dt)
        self._refresh()

    # ------------------------------------------------------------------ faults
    def inject_alarm(self, kind: str) -> None:
        """Raise an alarm condition ('overload', 'overheat', 'voltage', 'angle', ...) until cleared.

        'overheat' also heats the servo above its Temperature Limit and 'voltage' drops the supply
        below Min Voltage Limit, so the readings agree with the error bits.
        """
        if kind not in ALARMS:
            raise ValueError(f"unknown alarm {kind!r} (known: {', '.join(ALARMS)})")
        self.forced_alarms.add(kind)
        if kind == "overheat":
            self.temperature = float(self._get("temperature_limit") + 2)
        elif kind == "voltage":
            self.supply_voltage = max(0.0, self._voltage_limits()[0] - 1.0)
        elif kind == "overload":
            self._overload_latched = True
        self._check_alarms(0.0)
        self._refresh()

    def clear_alarm(self, kind: str | None = None) -> None:
        """Remove an injected alarm condition (all when ``kind`` is None) and restore the readings.

        The shutdown itself stays until the host clears it as on real hardware (a non-zero Torque
        Limit on 1.0, a reboot on 2.0).
        """
        kinds: Iterable[str] = ALARMS if kind is None else (kind,)
        for name in kinds:
            if name not in ALARMS:
                raise ValueError(f"unknown alarm {name!r}")
            self.forced_alarms.discard(name)
            if name == "overheat":
                self.temperature = self.ambient_temperature
            elif name == "voltage":
                self.supply_voltage = self.nominal_voltage
            elif name == "overload":
                self._overload_latched = False
                self._overload_timer = 0.0
        self._refresh()

    def reboot(self) -> None:
        """Protocol 2.0 REBOOT: RAM back to its defaults, hardware errors cleared, torque off."""
        eeprom = bytes(self.memory)
        self.registers.reset()
        for reg in self.table.registers.values():
            if reg.eeprom:
                self.memory[reg.address : reg.end] = eeprom[reg.address : reg.end]
        self._overload_latched = "overload" in self.forced_alarms
        self._overload_timer = 0.0
        self._set("goal_position", self.present_position)
        self._refresh()

    # ------------------------------------------------------------------ bus API
    def read(self, address: int, length: int) -> bytes:
        """Control-table bytes [address, address+length)."""
        return self.registers.read(address, length)

    def write(self, address: int, data: bytes) -> None:
        """Write bytes as one WRITE instruction would: all checked first, then applied together."""
        previous_torque = self.torque_enabled
        staged = self.registers.staged(address, data, previous_torque)
        if self.protocol != PROTOCOL_1 and self._get("hardware_error_status"):
            # After a shutdown only a reboot turns torque back on.
            te = self.table["torque_enable"]
            staged[te.address] = 0
        self.memory[:] = staged
        if not previous_torque and self.torque_enabled:
            self._overload_timer = 0.0
        self._refresh()

    def status_error(self) -> int:
        """The hardware part of this servo's status-packet error byte."""
        if self.protocol == PROTOCOL_1:
            return self._conditions()
        return P2_ERROR_ALERT if self._get("hardware_error_status") else 0

    def baud(self) -> int:
        """The bit rate its Baud Rate register selects (it only hears packets at that rate)."""
        return baud_from_register(self.protocol, self._get("baud_rate"))

    def get(self, name: str) -> int:
        """A register value by name or role (signed registers decoded)."""
        return self._get(name)

    # ------------------------------------------------------------------ internals
    def _voltage_limits(self) -> tuple[float, float]:
        return (self._get("min_voltage_limit") * 0.1, self._get("max_voltage_limit") * 0.1)

    def _continuous_mode(self) -> bool:
        if self.protocol == PROTOCOL_1:
            return self._get("cw_angle_limit") == 0 and self._get("ccw_angle_limit") == 0
        return self._get("operating_mode") == P2_VELOCITY_MODE

    def _limits(self) -> tuple[int, int]:
        return self._get("min_position_limit"), self._get("max_position_limit")

    def _clamped_target(self) -> float:
        lo, hi = self._limits()
        goal = self._get("goal_position")
        if self.protocol != PROTOCOL_1 and self._get("operating_mode") == P2_EXTENDED_POSITION_MODE:
            return float(goal)
        return float(min(max(goal, lo), hi))

    def _max_rpm(self) -> float:
        return self.table.max_speed_rpm

    def _target_velocity_ticks(self) -> float:
        """Signed speed the servo drives at [ticks/s] (sign only meaningful in continuous modes)."""
        unit = self.table.speed_unit_rpm
        if self.protocol == PROTOCOL_1:
            raw = self._get("moving_speed")
            if self._continuous_mode():
                rpm = min((raw & 0x3FF) * unit, self._max_rpm())
                return _rpm_to_ticks(-rpm if raw & P1_SIGN_BIT else rpm)
            rpm = self._max_rpm() if raw == 0 else min(raw * unit, self._max_rpm())
            return _rpm_to_ticks(rpm)
        limit_rpm = min(self._get("velocity_limit") * unit, self._max_rpm())
        if self._continuous_mode():
            rpm = self._get("goal_velocity") * unit
            return _rpm_to_ticks(max(-limit_rpm, min(limit_rpm, rpm)))
        raw = self._get("profile_velocity")
        rpm = limit_rpm if raw == 0 else min(raw * unit, limit_rpm)
        return _rpm_to_ticks(rpm)

    def _output_on(self) -> bool:
        if not self.torque_enabled:
            return False
        if self.protocol == PROTOCOL_1:
            return self._get("torque_limit") > 0
        return not self._get("hardware_error_status")

    def _torque_capacity(self) -> float:
        if self.protocol == PROTOCOL_1:
            return self._get("torque_limit") / float(P1_MAX_TORQUE_LIMIT)
        return 1.0

    def _update_load(self, output_on: bool, ticks_per_s: float) -> None:
        if not output_on:
            self._load = 0.0
            self._overload_timer = 0.0
            return
        no_load = _rpm_to_ticks(self._max_rpm())
        demanded = self.external_load
        if ticks_per_s:
            demanded += math.copysign(FRICTION_LOAD + SPEED_LOAD * abs(ticks_per_s) / no_load, ticks_per_s)
        capacity = self._torque_capacity()
        self._load = max(-capacity, min(capacity, demanded))
        self._overload_pending = abs(demanded) > capacity

    def _update_temperature(self, dt: float) -> None:
        if "overheat" in self.forced_alarms:
            return
        target = self.ambient_temperature + FULL_LOAD_HEATING_C * abs(self._load)
        self.temperature = target + (self.temperature - target) * math.exp(-dt / THERMAL_TIME_CONSTANT_S)

    def _conditions(self) -> int:
        """Present alarm conditions in the Protocol 1.0 bit layout."""
        bits = 0
        for kind in self.forced_alarms:
            bits |= ALARMS[kind][0]
        lo, hi = self._voltage_limits()
        if not lo <= self.supply_voltage <= hi:
            bits |= ERROR_INPUT_VOLTAGE
        if self.temperature > self._get("temperature_limit"):
            bits |= ERROR_OVERHEATING
        if self._overload_latched:
            bits |= ERROR_OVERLOAD
        if self.protocol == PROTOCOL_1 and not self._continuous_mode():
            lo_t, hi_t = self._limits()
            if not lo_t <= self._get("goal_position") <= hi_t:
                bits |= ERROR_ANGLE_LIMIT
        return bits

    def _check_alarms(self, dt: float) -> None:
        if self._overload_pending and self._output_on():
            self._overload_timer += dt
            if self._overload_timer >= OVERLOAD_TIME_S:
                self._overload_latched = True
        else:
            self._overload_timer = 0.0
        conditions = self._conditions()
        shutdown = self._get("shutdown")
        if self.protocol == PROTOCOL_1:
            if conditions & shutdown and self._get("torque_limit"):
                self._set("torque_limit", 0)
            return
        hw = _p1_to_hw(conditions) & shutdown
        for kind in self.forced_alarms:
            hw |= ALARMS[kind][1] & shutdown
        if hw:
            self._set("hardware_error_status", self._get("hardware_error_status") | hw)
            self._set("torque_enable", 0)

    def _refresh(self) -> None:
        """Write the simulated state into the read-only registers."""
        self._set("present_position", self.present_position)
        speed = self.present_speed
        self._set("present_speed", encode_p1_signed(speed) if self.protocol == PROTOCOL_1 else speed)
        load_raw = round(self._load / LOAD_UNIT_FRACTION)
        if self.protocol == PROTOCOL_1:
            self._set("present_load", encode_p1_signed(load_raw))
        else:
            reg = self.table["present_load"]
            self.memory[reg.address : reg.end] = self.table.encode_load(self._load).to_bytes(2, "little")
        volts = round(self.supply_voltage / 0.1)
        self._set("present_voltage", volts)
        self._set("present_temperature", max(0, min(255, round(self.temperature))))
        settling = not self._continuous_mode() and abs(self._clamped_target() - self.position) >= 0.5
        moving = self._output_on() and (abs(self._speed_raw) > 0.5 or settling)
        self._set("moving", 1 if moving else 0)
        self._set("realtime_tick", int(self._tick_ms) % 32768)
        if self.protocol != PROTOCOL_1:
            self._set("moving_status", 0x02 if moving else 0x01)
            self._set("position_trajectory", round(self._clamped_target()))
            self._set("velocity_trajectory", speed if moving else 0)


def _rpm_to_ticks(rpm: float) -> float:
    return rpm * TICKS_PER_REV / 60.0


def _p1_to_hw(bits: int) -> int:
    """The Hardware Error Status bits of the conditions set in a Protocol 1.0 error byte."""
    out = 0
    for p1, hw in ALARMS.values():
        if bits & p1:
            out |= hw
    return out
