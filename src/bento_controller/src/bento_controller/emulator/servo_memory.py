"""The control-table memory of one simulated servo: its bytes, and the checks a WRITE passes first.

Kept apart from the motion model so the rules of what a servo accepts (read-only and EEPROM items,
each register's range, 2.0's goal limits) read as one list, as in the e-manual.
"""

from __future__ import annotations

from bento_controller.control_table import (
    MAX_TICK,
    P1_MAX_MOVING_SPEED,
    P1_MAX_TORQUE_LIMIT,
    PROTOCOL_1,
    ControlTable,
    to_signed,
)
from bento_controller.registers import Register

P2_POSITION_MODE = 3
P2_EXTENDED_POSITION_MODE = 4
P2_VELOCITY_MODE = 1
P2_MAX_VELOCITY_VALUE = 1023

# Access failures the bus layer turns into Protocol 1.0 error bits or Protocol 2.0 error codes.
ACCESS_RANGE = "range"  # a value or address outside what the register accepts
ACCESS_DENIED = "access"  # read-only register, or EEPROM written with torque on (2.0)
ACCESS_LIMIT = "limit"  # a value outside a configured limit (2.0 Goal Position vs position limits)

# Highest value each register accepts (registers not listed accept their whole width).
_P1_LIMITS = {
    "goal_position": MAX_TICK, "torque_limit": P1_MAX_TORQUE_LIMIT, "max_torque": P1_MAX_TORQUE_LIMIT,
    "cw_angle_limit": MAX_TICK, "ccw_angle_limit": MAX_TICK, "torque_enable": 1, "led": 1, "id": 253,
    "return_delay_time": 254, "status_return_level": 2,
}
_P2_LIMITS = {
    "torque_enable": 1, "led": 1, "id": 252, "return_delay_time": 254, "status_return_level": 2,
    "max_position_limit": MAX_TICK, "min_position_limit": MAX_TICK, "profile_velocity": 32767,
    "velocity_limit": P2_MAX_VELOCITY_VALUE,
}
P1_WHEEL_MAX_MOVING_SPEED = 2047  # wheel mode: bit 10 is the direction


class AccessError(Exception):
    """A read or write the servo refuses; ``kind`` is one of the ACCESS_* constants."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind


def pack(reg: Register, value: int) -> bytes:
    """``value`` in the register's width, little-endian (two's complement for negative values)."""
    return (value & ((1 << (8 * reg.size)) - 1)).to_bytes(reg.size, "little")


class ControlMemory:
    """The bytes of one control table, read and written by register name or by address."""

    def __init__(self, table: ControlTable):
        self.table = table
        self.data = bytearray(table.size)
        # name -> (address, end, sign bits or 0): the hot path of the motion model reads by name.
        self._layout = {
            name: (reg.address, reg.end, 8 * reg.size if reg.signed else 0)
            for name, reg in table.registers.items()
        }

    def get(self, name: str) -> int:
        """A register value by name or role (signed registers decoded)."""
        try:
            address, end, bits = self._layout[name]
        except KeyError:
            self.table[name]  # raises the table's KeyError naming model and protocol
            raise
        value = int.from_bytes(self.data[address:end], "little")
        return to_signed(value, bits) if bits else value

    def set(self, name: str, value: int) -> None:
        address, end, _ = self._layout[name]
        self.data[address:end] = (int(value) & ((1 << (8 * (end - address))) - 1)).to_bytes(
            end - address, "little"
        )

    def reset(self) -> None:
        """Every register back to its factory default (the firmware version as emulated)."""
        self.data[:] = bytes(len(self.data))
        for reg in self.table.registers.values():
            if reg.default is not None:
                self.data[reg.address : reg.end] = pack(reg, reg.default)
        self.set("firmware_version", self.table.firmware_version)
        if self.table.protocol == PROTOCOL_1:
            self.set("torque_limit", self.get("max_torque"))

    def read(self, address: int, length: int) -> bytes:
        """Control-table bytes [address, address+length)."""
        if length < 0 or address < 0 or address + length > self.table.size:
            raise AccessError(ACCESS_RANGE, f"read {address}+{length} is outside the control table")
        return bytes(self.data[address : address + length])

    def staged(self, address: int, data: bytes, torque_on: bool) -> bytearray:
        """The memory as one WRITE of ``data`` at ``address`` would leave it, every item checked
        first (AccessError for the first refusal); nothing is applied."""
        end = address + len(data)
        if address < 0 or end > self.table.size or not data:
            raise AccessError(ACCESS_RANGE, f"write {address}+{len(data)} is outside the control table")
        touched = self._registers_in(address, end)
        for reg in touched:
            if not reg.writable:
                raise AccessError(ACCESS_DENIED, f"{reg.name} is read-only")
            if reg.eeprom and torque_on and self.table.protocol != PROTOCOL_1:
                raise AccessError(ACCESS_DENIED, f"{reg.name} is EEPROM and torque is on")
        staged = bytearray(self.data)
        staged[address:end] = data
        for reg in touched:
            self._validate(reg, _value_in(self.table, staged, reg.name), staged)
        return staged

    def _registers_in(self, start: int, end: int) -> list[Register]:
        seen = {}
        for reg in self.table.registers.values():
            if reg.address < end and reg.end > start:
                seen[reg.address] = reg
        return [seen[a] for a in sorted(seen)]

    def _validate(self, reg: Register, value: int, staged: bytearray) -> None:
        name = reg.name
        if self.table.protocol == PROTOCOL_1:
            limit = _P1_LIMITS.get(name)
            if name == "moving_speed":
                wheel = _value_in(self.table, staged, "cw_angle_limit") == 0 == \
                    _value_in(self.table, staged, "ccw_angle_limit")
                limit = P1_WHEEL_MAX_MOVING_SPEED if wheel else P1_MAX_MOVING_SPEED
        else:
            limit = _P2_LIMITS.get(name)
            self._check_p2_goal(name, value, staged)
        if limit is not None and not 0 <= value <= limit:
            raise AccessError(ACCESS_RANGE, f"{name} {value} is outside 0..{limit}")

    def _check_p2_goal(self, name: str, value: int, staged: bytearray) -> None:
        """2.0 refuses a goal outside the configured limits (1.0 takes it and raises the alarm)."""
        if name == "goal_position" and _value_in(self.table, staged, "operating_mode") == P2_POSITION_MODE:
            lo = _value_in(self.table, staged, "min_position_limit")
            hi = _value_in(self.table, staged, "max_position_limit")
            if not lo <= value <= hi:
                raise AccessError(ACCESS_LIMIT, f"goal position {value} is outside {lo}..{hi}")
        if name == "goal_velocity":
            vmax = _value_in(self.table, staged, "velocity_limit")
            if abs(value) > vmax:
                raise AccessError(ACCESS_LIMIT, f"goal velocity {value} is above the limit {vmax}")


def _value_in(table: ControlTable, memory: bytearray, name: str) -> int:
    reg = table[name]
    value = int.from_bytes(bytes(memory[reg.address : reg.end]), "little")
    return to_signed(value, 8 * reg.size) if reg.signed else value
