"""Dynamixel MX control tables, units and error bits (Protocol 1.0 and MX(2.0) firmware on Protocol 2.0).

The driver, the bus emulator and the servo plant model all read their register addresses, sizes,
units and error bits from here, so each fact lives in exactly one place. The values are those of the
ROBOTIS e-manual pages for the MX-28/64/106 (Protocol 1.0) and MX-28/64/106(2.0) servos.

Registers are looked up by their e-manual name in snake_case (``"moving_speed"``,
``"profile_velocity"``) or by a protocol-neutral role that names the same register on both
protocols (``"goal_speed"``, ``"min_position_limit"``, ``"present_speed"``, ...), so code that only
needs goal/present values can be written once for both protocols.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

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

# Protocol 1.0 status packet error bits.
ERROR_INPUT_VOLTAGE = 0x01
ERROR_ANGLE_LIMIT = 0x02
ERROR_OVERHEATING = 0x04
ERROR_RANGE = 0x08
ERROR_CHECKSUM = 0x10
ERROR_OVERLOAD = 0x20
ERROR_INSTRUCTION = 0x40
P1_ERROR_BITS: Mapping[int, str] = {
    ERROR_INPUT_VOLTAGE: "input voltage",
    ERROR_ANGLE_LIMIT: "angle limit",
    ERROR_OVERHEATING: "overheating",
    ERROR_RANGE: "range",
    ERROR_CHECKSUM: "checksum",
    ERROR_OVERLOAD: "overload",
    ERROR_INSTRUCTION: "instruction",
}

# Protocol 2.0 status packet error byte: bit 7 = alert (read Hardware Error Status), bits 0-6 = a code.
P2_ERROR_ALERT = 0x80
P2_ERROR_CODE_MASK = 0x7F
P2_ERROR_RESULT_FAIL = 1
P2_ERROR_INSTRUCTION = 2
P2_ERROR_CRC = 3
P2_ERROR_DATA_RANGE = 4
P2_ERROR_DATA_LENGTH = 5
P2_ERROR_DATA_LIMIT = 6
P2_ERROR_ACCESS = 7
P2_ERROR_CODES: Mapping[int, str] = {
    P2_ERROR_RESULT_FAIL: "result fail",
    P2_ERROR_INSTRUCTION: "instruction",
    P2_ERROR_CRC: "crc",
    P2_ERROR_DATA_RANGE: "data range",
    P2_ERROR_DATA_LENGTH: "data length",
    P2_ERROR_DATA_LIMIT: "data limit",
    P2_ERROR_ACCESS: "access",
}

# Protocol 2.0 Hardware Error Status (70) and Shutdown (63) bits.
HW_ERROR_INPUT_VOLTAGE = 0x01
HW_ERROR_OVERHEATING = 0x04
HW_ERROR_MOTOR_ENCODER = 0x08
HW_ERROR_ELECTRICAL_SHOCK = 0x10
HW_ERROR_OVERLOAD = 0x20
P2_HARDWARE_ERROR_BITS: Mapping[int, str] = {
    HW_ERROR_INPUT_VOLTAGE: "input voltage",
    HW_ERROR_OVERHEATING: "overheating",
    HW_ERROR_MOTOR_ENCODER: "motor encoder",
    HW_ERROR_ELECTRICAL_SHOCK: "electrical shock",
    HW_ERROR_OVERLOAD: "overload",
}

# Alarm kinds shared by the emulator's fault injection and the driver's diagnostics, with the bit
# each sets on either protocol (P1 status error / Shutdown; P2 Hardware Error Status / Shutdown).
ALARMS: Mapping[str, tuple[int, int]] = {
    "voltage": (ERROR_INPUT_VOLTAGE, HW_ERROR_INPUT_VOLTAGE),
    "overheat": (ERROR_OVERHEATING, HW_ERROR_OVERHEATING),
    "overload": (ERROR_OVERLOAD, HW_ERROR_OVERLOAD),
    "angle": (ERROR_ANGLE_LIMIT, 0),
    "electrical_shock": (0, HW_ERROR_ELECTRICAL_SHOCK),
    "encoder": (0, HW_ERROR_MOTOR_ENCODER),
}

# Baud Rate register encodings.
_P1_BAUD_SPECIAL = {250: 2250000, 251: 2500000, 252: 3000000}
_P2_BAUD = {0: 9600, 1: 57600, 2: 115200, 3: 1000000, 4: 2000000, 5: 3000000, 6: 4000000, 7: 4500000}


@dataclass(frozen=True)
class Register:
    """One control-table item. ``default`` is the factory value (None where the servo sets it)."""

    name: str
    address: int
    size: int
    writable: bool = True
    eeprom: bool = False
    default: int | None = None
    signed: bool = False

    @property
    def end(self) -> int:
        return self.address + self.size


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


# Roles the per-cycle state read decodes, per protocol (all inside ``state_block``).
STATE_ROLES: Mapping[float, tuple[str, ...]] = {
    PROTOCOL_1: (
        "torque_limit",
        "present_position",
        "present_speed",
        "present_load",
        "present_voltage",
        "present_temperature",
    ),
    PROTOCOL_2: (
        "moving",
        "present_load",
        "present_speed",
        "present_position",
        "present_voltage",
        "present_temperature",
    ),
}


def _p1_registers(model: str) -> list[Register]:
    model_number = {"MX-28": 29, "MX-64": 310, "MX-106": 320}[model]
    regs = [
        Register("model_number", 0, 2, False, True, model_number),
        Register("firmware_version", 2, 1, False, True, None),
        Register("id", 3, 1, True, True, 1),
        Register("baud_rate", 4, 1, True, True, 34),
        Register("return_delay_time", 5, 1, True, True, 250),
        Register("cw_angle_limit", 6, 2, True, True, 0),
        Register("ccw_angle_limit", 8, 2, True, True, 4095),
        Register("temperature_limit", 11, 1, True, True, 80),
        Register("min_voltage_limit", 12, 1, True, True, 60),
        Register("max_voltage_limit", 13, 1, True, True, 240),
        Register("max_torque", 14, 2, True, True, 1023),
        Register("status_return_level", 16, 1, True, True, 2),
        Register("alarm_led", 17, 1, True, True, 36),
        Register("shutdown", 18, 1, True, True, 36),
        Register("multi_turn_offset", 20, 2, True, True, 0),
        Register("resolution_divider", 22, 1, True, True, 1),
        Register("torque_enable", 24, 1, True, False, 0),
        Register("led", 25, 1, True, False, 0),
        Register("d_gain", 26, 1, True, False, 0),
        Register("i_gain", 27, 1, True, False, 0),
        Register("p_gain", 28, 1, True, False, 32),
        Register("goal_position", 30, 2, True, False, None),
        Register("moving_speed", 32, 2, True, False, 0),
        Register("torque_limit", 34, 2, True, False, None),
        Register("present_position", 36, 2, False, False, None),
        Register("present_speed", 38, 2, False, False, 0),
        Register("present_load", 40, 2, False, False, 0),
        Register("present_voltage", 42, 1, False, False, None),
        Register("present_temperature", 43, 1, False, False, None),
        Register("registered", 44, 1, False, False, 0),
        Register("moving", 46, 1, False, False, 0),
        Register("lock", 47, 1, True, False, 0),
        Register("punch", 48, 2, True, False, 0),
        Register("realtime_tick", 50, 2, False, False, 0),
    ]
    if model != "MX-28":
        regs += [
            Register("current", 68, 2, True, False, 2048),
            Register("torque_control_mode_enable", 70, 1, True, False, 0),
            Register("goal_torque", 71, 2, True, False, 0),
        ]
    regs.append(Register("goal_acceleration", 73, 1, True, False, 0))
    return regs


def _p2_registers(model: str) -> list[Register]:
    model_number = {"MX-28": 30, "MX-64": 311, "MX-106": 321}[model]
    velocity_limit = {"MX-28": 380, "MX-64": 435, "MX-106": 360}[model]
    regs = [
        Register("model_number", 0, 2, False, True, model_number),
        Register("model_information", 2, 4, False, True, 0),
        Register("firmware_version", 6, 1, False, True, None),
        Register("id", 7, 1, True, True, 1),
        Register("baud_rate", 8, 1, True, True, 1),
        Register("return_delay_time", 9, 1, True, True, 250),
        Register("drive_mode", 10, 1, True, True, 0),
        Register("operating_mode", 11, 1, True, True, 3),
        Register("secondary_id", 12, 1, True, True, 255),
        Register("protocol_type", 13, 1, True, True, 2),
        Register("homing_offset", 20, 4, True, True, 0, signed=True),
        Register("moving_threshold", 24, 4, True, True, 10),
        Register("temperature_limit", 31, 1, True, True, 80),
        Register("max_voltage_limit", 32, 2, True, True, 160),
        Register("min_voltage_limit", 34, 2, True, True, 95),
        Register("pwm_limit", 36, 2, True, True, 885),
    ]
    if model != "MX-28":
        regs.append(Register("current_limit", 38, 2, True, True, {"MX-64": 1941, "MX-106": 2047}[model]))
    regs += [
        Register("acceleration_limit", 40, 4, True, True, 32767),
        Register("velocity_limit", 44, 4, True, True, velocity_limit),
        Register("max_position_limit", 48, 4, True, True, 4095),
        Register("min_position_limit", 52, 4, True, True, 0),
        Register("shutdown", 63, 1, True, True, 52),
        Register("torque_enable", 64, 1, True, False, 0),
        Register("led", 65, 1, True, False, 0),
        Register("status_return_level", 68, 1, True, False, 2),
        Register("registered_instruction", 69, 1, False, False, 0),
        Register("hardware_error_status", 70, 1, False, False, 0),
        Register("velocity_i_gain", 76, 2, True, False, 1920),
        Register("velocity_p_gain", 78, 2, True, False, 100),
        Register("position_d_gain", 80, 2, True, False, 0),
        Register("position_i_gain", 82, 2, True, False, 0),
        Register("position_p_gain", 84, 2, True, False, 850),
        Register("feedforward_2nd_gain", 88, 2, True, False, 0),
        Register("feedforward_1st_gain", 90, 2, True, False, 0),
        Register("bus_watchdog", 98, 1, True, False, 0),
        Register("goal_pwm", 100, 2, True, False, 0, signed=True),
    ]
    if model != "MX-28":
        regs.append(Register("goal_current", 102, 2, True, False, 0, signed=True))
    regs += [
        Register("goal_velocity", 104, 4, True, False, 0, signed=True),
        Register("profile_acceleration", 108, 4, True, False, 0),
        Register("profile_velocity", 112, 4, True, False, 0),
        Register("goal_position", 116, 4, True, False, None),
        Register("realtime_tick", 120, 2, False, False, 0),
        Register("moving", 122, 1, False, False, 0),
        Register("moving_status", 123, 1, False, False, 0),
        Register("present_pwm", 124, 2, False, False, 0, signed=True),
        Register(
            "present_current" if model != "MX-28" else "present_load", 126, 2, False, False, 0, signed=True
        ),
        Register("present_velocity", 128, 4, False, False, 0, signed=True),
        Register("present_position", 132, 4, False, False, None, signed=True),
        Register("velocity_trajectory", 136, 4, False, False, 0, signed=True),
        Register("position_trajectory", 140, 4, False, False, 0, signed=True),
        Register("present_input_voltage", 144, 2, False, False, None),
        Register("present_temperature", 146, 1, False, False, None),
    ]
    return regs


# Protocol-neutral role -> e-manual register name, per protocol.
_ROLES: Mapping[float, Mapping[str, str]] = {
    PROTOCOL_1: {
        "min_position_limit": "cw_angle_limit",
        "max_position_limit": "ccw_angle_limit",
        "goal_speed": "moving_speed",
        "alarm_shutdown": "shutdown",
    },
    PROTOCOL_2: {
        "goal_speed": "profile_velocity",
        "present_speed": "present_velocity",
        "present_voltage": "present_input_voltage",
        "alarm_shutdown": "shutdown",
    },
}

# Emulated firmware versions (the e-manual gives none; Realtime Tick needs P1 firmware >= 40).
_FIRMWARE_VERSION = {PROTOCOL_1: 41, PROTOCOL_2: 46}

_STATE_BLOCK = {PROTOCOL_1: (34, 10), PROTOCOL_2: (122, 25)}
_COMMAND_BLOCK = {PROTOCOL_1: (30, 4), PROTOCOL_2: (112, 8)}
_TABLE_SIZE = {PROTOCOL_1: 74, PROTOCOL_2: 147}
_SPEED_UNIT_RPM = {PROTOCOL_1: 0.114, PROTOCOL_2: 0.229}


def _build(model: str, protocol: float) -> ControlTable:
    regs = _p1_registers(model) if protocol == PROTOCOL_1 else _p2_registers(model)
    by_name: dict[str, Register] = {r.name: r for r in regs}
    for role, name in _ROLES[protocol].items():
        by_name[role] = by_name[name]
    if "present_load" not in by_name:
        by_name["present_load"] = by_name["present_current"]
    return ControlTable(
        model=model,
        protocol=protocol,
        model_number=int(by_name["model_number"].default or 0),
        firmware_version=_FIRMWARE_VERSION[protocol],
        size=_TABLE_SIZE[protocol],
        registers=by_name,
        speed_unit_rpm=_SPEED_UNIT_RPM[protocol],
        spec=MODEL_SPECS[model],
        state_block=_STATE_BLOCK[protocol],
        command_block=_COMMAND_BLOCK[protocol],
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


def describe_p1_error(error: int) -> list[str]:
    """Names of the Protocol 1.0 status error bits set in ``error``."""
    return [name for bit, name in P1_ERROR_BITS.items() if error & bit]


def describe_p2_error(error: int) -> list[str]:
    """Names for a Protocol 2.0 status error byte (the alert bit and the error code)."""
    out = []
    if error & P2_ERROR_ALERT:
        out.append("hardware alert")
    code = error & P2_ERROR_CODE_MASK
    if code:
        out.append(P2_ERROR_CODES.get(code, f"error code {code}"))
    return out


def describe_hardware_error(status: int) -> list[str]:
    """Names of the Protocol 2.0 Hardware Error Status (or Shutdown) bits set in ``status``."""
    return [name for bit, name in P2_HARDWARE_ERROR_BITS.items() if status & bit]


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
