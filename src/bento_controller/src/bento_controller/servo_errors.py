"""Dynamixel MX error bits and alarm kinds (Protocol 1.0 status errors, Protocol 2.0 error codes and
Hardware Error Status), each with the name the driver's diagnostics report.

The driver decodes them, the emulator's servos raise them, and fault injection names the alarms:
one table each, with the bit values of the ROBOTIS e-manual, so the three cannot disagree.
"""

from __future__ import annotations

from typing import Mapping

# Protocol 1.0 status packet error bits.
P1_ERROR_BITS: Mapping[int, str] = {
    0x01: "input voltage", 0x02: "angle limit", 0x04: "overheating", 0x08: "range", 0x10: "checksum",
    0x20: "overload", 0x40: "instruction",
}
(ERROR_INPUT_VOLTAGE, ERROR_ANGLE_LIMIT, ERROR_OVERHEATING, ERROR_RANGE, ERROR_CHECKSUM, ERROR_OVERLOAD,
 ERROR_INSTRUCTION) = P1_ERROR_BITS

# Protocol 2.0 status packet error byte: bit 7 = alert (read Hardware Error Status), bits 0-6 = a code.
P2_ERROR_ALERT = 0x80
P2_ERROR_CODE_MASK = 0x7F
P2_ERROR_CODES: Mapping[int, str] = {
    1: "result fail", 2: "instruction", 3: "crc", 4: "data range", 5: "data length", 6: "data limit",
    7: "access",
}
(P2_ERROR_RESULT_FAIL, P2_ERROR_INSTRUCTION, P2_ERROR_CRC, P2_ERROR_DATA_RANGE, P2_ERROR_DATA_LENGTH,
 P2_ERROR_DATA_LIMIT, P2_ERROR_ACCESS) = P2_ERROR_CODES

# Protocol 2.0 Hardware Error Status (70) and Shutdown (63) bits.
P2_HARDWARE_ERROR_BITS: Mapping[int, str] = {
    0x01: "input voltage", 0x04: "overheating", 0x08: "motor encoder", 0x10: "electrical shock",
    0x20: "overload",
}
(HW_ERROR_INPUT_VOLTAGE, HW_ERROR_OVERHEATING, HW_ERROR_MOTOR_ENCODER, HW_ERROR_ELECTRICAL_SHOCK,
 HW_ERROR_OVERLOAD) = P2_HARDWARE_ERROR_BITS

# The Protocol 1.0 bits that are alarm conditions (the others report a refused instruction).
P1_ALARM_BITS = ERROR_INPUT_VOLTAGE | ERROR_ANGLE_LIMIT | ERROR_OVERHEATING | ERROR_OVERLOAD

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
