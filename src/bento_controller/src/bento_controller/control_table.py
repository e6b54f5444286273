"""Dynamixel MX control tables and units (Protocol 1.0 and MX(2.0) firmware on Protocol 2.0).

The driver, the bus emulator and the servo plant model all read their register addresses, sizes and
units from here (the registers themselves from :mod:`bento_controller.registers`, the error bits
from :mod:`bento_controller.servo_errors`), so each fact lives in exactly one place. The values are
those of the ROBOTIS e-manual pages for the MX-28/64/106 (Protocol 1.0) and MX-28/64/106(2.0) servos.

Registers are looked up by their e-manual name in snake_case (``"moving_speed"``,
``"profile_velocity"``) or by a protocol-neutral role that names the same register on both
protocols (``"goal_speed"``, ``"min_position_limit"``, ``"present_speed"``, ...), so code that only
needs goal/present values can be written once for both protocols.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from bento_controller.registers import P1_LAYOUT, P2_LAYOUT, Layout, Register

PROTOCOL_1 = 1.0
PROTOCOL_2 = 2.0
PROTOCOLS = (PROTOCOL_1, PROTOCOL_2)
MODELS = ("MX-28", "MX-64", "MX-106")

BROADCAST_ID = 0xFE
MAX_ID = {PROTOCOL_1: 253, PROTOCOL_2: 252}

TICKS_PER_REV = 4096
MIN_TICK = 0
MAX_TICK = 4095
CENTER_TICK = 2048
RAD_PER_TICK = 2.0 * math.pi / TICKS_PER_REV

RETURN_DELAY_UNIT_S = 2e-6  # Return Delay Time register: 2 us per unit, both protocols
VOLTAGE_UNIT_V = 0.1  # Present Voltage (P1) / Present Input Voltage (P2)
LOAD_UNIT_FRACTION = 0.001  # Present Load: 0.1 % of maximum torque per unit
P1_SIGN_BIT = 0x400  # bit 10 of Present Speed / Present Load / wheel-mode Moving Speed: 1 = CW
P1_MAGNITUDE_MASK = 0x3FF
P1_MAX_MOVING_SPEED = 1023  # joint mode; 0 means "maximum, no speed control"
P1_MAX_TORQUE_LIMIT = 1023

# Baud Rate register encodings.
_P1_BAUD_SPECIAL = {250: 2250000, 251: 2500000, 252: 3000000}
_P2_BAUD = {0: 9600, 1: 57600, 2: 115200, 3: 1000000, 4: 2000000, 5: 3000000, 6: 4000000, 7: 4500000}


@dataclass(frozen=True)
class ModelSpec:
    """Physical data of a servo model at its recommended 12 V supply."""

    name: str
    no_load_speed_rpm: float
    stall_torque_nm: float
    gear_ratio: float


MODEL_SPECS: Mapping[str, ModelSpec] = {
    "MX-28": ModelSpec("MX-28", 55.0, 2.5, 193.0),
    "MX-64": ModelSpec("MX-64", 63.0, 6.0, 200.0),
    "MX-106": ModelSpec("MX-106", 45.0, 8.4, 225.0),
}


@dataclass(frozen=True)
class ControlTable:
    """The control table of one model on one protocol, with the blocks the bus loop moves each cycle.

    ``state_block`` = (address, length) of the contiguous block read for every servo per cycle;
    ``command_block`` = (address, length) of the block written by one sync write per cycle (goal
    position and goal speed, in the order the table holds them).
    """

    model: str
    protocol: float
    model_number: int
    firmware_version: int
    size: int
    registers: Mapping[str, Register]
    speed_unit_rpm: float
    spec: ModelSpec
    state_block: tuple[int, int]
    command_block: tuple[int, int]

    def __getitem__(self, name: str) -> Register:
        try:
            return self.registers[name]
        except KeyError:
            raise KeyError(f"{self.model} on protocol {self.protocol:.1f} has no register {name!r}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.registers

    def address(self, name: str) -> int:
        return self[name].address

    def item_size(self, name: str) -> int:
        return self[name].size

    def offset_in_state(self, name: str) -> int:
        """Byte offset of a register inside ``state_block``; KeyError if the block does not hold it."""
        reg = self[name]
        start, length = self.state_block
        if reg.address < start or reg.end > start + length:
            raise KeyError(f"{reg.name} is not in the state block {start}+{length}")
        return reg.address - start

    @property
    def max_speed_rpm(self) -> float:
        """The fastest the servo turns: its no-load speed (what goal speed 0 means)."""
        return self.spec.no_load_speed_rpm

    @property
    def goal_speed_limit(self) -> int:
        """The largest goal speed (Moving Speed / Profile Velocity) a joint-mode command sends [units]."""
        if self.protocol == PROTOCOL_1:
            return P1_MAX_MOVING_SPEED
        return int(self.registers["velocity_limit"].default or P1_MAX_MOVING_SPEED)

    def decode_speed(self, raw: int) -> int:
        """Present Speed / Present Velocity as read to a signed value in raw units."""
        if self.protocol == PROTOCOL_1:
            return decode_p1_signed(raw)
        return to_signed(raw, 32)

    def encode_speed(self, value: int) -> int:
        """Signed present speed in raw units to its register encoding."""
        if self.protocol == PROTOCOL_1:
            return encode_p1_signed(value)
        return value & 0xFFFFFFFF

    def decode_load(self, raw: int) -> float:
        """Present Load (or Present Current on MX-64/106(2.0)) as a signed fraction of full torque."""
        if self.protocol == PROTOCOL_1:
            return decode_p1_signed(raw) * LOAD_UNIT_FRACTION
        value = to_signed(raw, 16)
        if "current_limit" in self.registers:
            return value / float(self.registers["current_limit"].default or 1)
        return value * LOAD_UNIT_FRACTION

    def encode_load(self, fraction: float) -> int:
        """Signed load fraction to the register encoding of Present Load / Present Current."""
        if self.protocol == PROTOCOL_1:
            return encode_p1_signed(round(fraction / LOAD_UNIT_FRACTION))
        if "current_limit" in self.registers:
            value = round(fraction * (self.registers["current_limit"].default or 1))
        else:
            value = round(fraction / LOAD_UNIT_FRACTION)
        return value & 0xFFFF

    def decode_state(self, block: bytes) -> dict[str, int]:
        """Split a ``state_block`` read into raw register values (speed/load stay in register encoding)."""
        start, length = self.state_block
        if len(block) != length:
            raise ValueError(f"state block is {length} bytes, got {len(block)}")
        out = {}
        for role in STATE_ROLES[self.protocol]:
            reg = self[role]
            off = reg.address - start
            out[role] = int.from_bytes(bytes(block[off : off + reg.size]), "little")
        return out

    def encode_command(self, goal_position: int, goal_speed: int) -> bytes:
        """The ``command_block`` bytes for one servo of a sync write."""
        start, length = self.command_block
        data = bytearray(length)
        for role, value in (("goal_position", goal_position), ("goal_speed", goal_speed)):
            reg = self[role]
            off = reg.address - start
            data[off : off + reg.size] = int(value).to_bytes(reg.size, "little")
        return bytes(data)


_LAYOUTS = {PROTOCOL_1: P1_LAYOUT, PROTOCOL_2: P2_LAYOUT}
STATE_ROLES: Mapping[float, tuple[str, ...]] = {p: layout.state_roles for p, layout in _LAYOUTS.items()}


def _build(model: str, protocol: float) -> ControlTable:
    layout: Layout = _LAYOUTS[protocol]
    by_name: dict[str, Register] = {r.name: r for r in layout.registers(model)}
    for role, name in layout.roles.items():
        by_name[role] = by_name[name]
    if "present_load" not in by_name:
        by_name["present_load"] = by_name["present_current"]
    return ControlTable(
        model=model,
        protocol=protocol,
        model_number=int(by_name["model_number"].default or 0),
        firmware_version=layout.firmware_version,
        size=layout.size,
        registers=by_name,
        speed_unit_rpm=layout.speed_unit_rpm,
        spec=MODEL_SPECS[model],
        state_block=layout.state_block,
        command_block=layout.command_block,
    )


_TABLES: dict[tuple[str, float], ControlTable] = {(m, p): _build(m, p) for m in MODELS for p in PROTOCOLS}


def normalize_model(model: str) -> str:
    """Accept 'MX-64', 'mx64', 'MX-64AT', 'MX-64(2.0)' and return the canonical 'MX-64'."""
    key = str(model).upper().replace("(2.0)", "").replace("_", "-").strip()
    for name in sorted(MODELS, key=len, reverse=True):
        compact = name.replace("-", "")
        if key.startswith(name) or key.replace("-", "").startswith(compact):
            return name
    raise ValueError("unknown servo model {!r} (known: {})".format(model, ", ".join(MODELS)))


def normalize_protocol(protocol: object) -> float:
    value = float(protocol)  # type: ignore[arg-type]
    if value not in PROTOCOLS:
        raise ValueError(f"unknown Dynamixel protocol {protocol!r} (1.0 or 2.0)")
    return value


def get_table(model: str, protocol: object = PROTOCOL_1) -> ControlTable:
    """The control table of ``model`` ('MX-28', 'MX-64', 'MX-106') on ``protocol`` (1.0 or 2.0)."""
    return _TABLES[(normalize_model(model), normalize_protocol(protocol))]


def table_for_model_number(model_number: int) -> ControlTable:
    """The table whose Model Number (address 0) is ``model_number``; ValueError if none is known."""
    for table in _TABLES.values():
        if table.model_number == model_number:
            return table
    raise ValueError(f"unknown Dynamixel model number {model_number}")


def to_signed(raw: int, bits: int) -> int:
    """Two's-complement decode of a ``bits``-wide register value."""
    raw &= (1 << bits) - 1
    return raw - (1 << bits) if raw & (1 << (bits - 1)) else raw


def decode_p1_signed(raw: int) -> int:
    """P1 Present Speed/Load: bits 0-9 magnitude, bit 10 set = CW, returned negative (CCW positive)."""
    magnitude = raw & P1_MAGNITUDE_MASK
    return -magnitude if raw & P1_SIGN_BIT else magnitude


def encode_p1_signed(value: int) -> int:
    """Inverse of :func:`decode_p1_signed`; the magnitude saturates at 1023."""
    magnitude = min(abs(int(value)), P1_MAGNITUDE_MASK)
    return magnitude | P1_SIGN_BIT if value < 0 else magnitude


def baud_from_register(protocol: object, value: int) -> int:
    """Bits per second encoded by a Baud Rate register value."""
    if normalize_protocol(protocol) == PROTOCOL_1:
        if value in _P1_BAUD_SPECIAL:
            return _P1_BAUD_SPECIAL[value]
        return round(2000000.0 / (value + 1))
    return _P2_BAUD[value]


def baud_to_register(protocol: object, baud: int) -> int:
    """Baud Rate register value for ``baud`` bps; ValueError if the servo cannot run at it exactly."""
    if normalize_protocol(protocol) == PROTOCOL_1:
        for value, bps in _P1_BAUD_SPECIAL.items():
            if bps == baud:
                return value
        value = round(2000000.0 / baud) - 1
        if 0 <= value <= 249 and abs(2000000.0 / (value + 1) - baud) / baud < 0.03:
            return value
    else:
        for value, bps in _P2_BAUD.items():
            if bps == baud:
                return value
    raise ValueError(f"baud rate {baud} is not available on protocol {normalize_protocol(protocol):.1f}")
