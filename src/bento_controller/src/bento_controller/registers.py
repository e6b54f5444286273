"""The MX control tables register by register, as the ROBOTIS e-manual lists them, and the per-protocol
facts about them: Protocol 1.0 (MX firmware 1.x) and MX(2.0) firmware on Protocol 2.0.

:mod:`bento_controller.control_table` builds one table per model and protocol from these.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping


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


def p1_registers(model: str) -> list[Register]:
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


def p2_registers(model: str) -> list[Register]:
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


@dataclass(frozen=True)
class Layout:
    """What one protocol's firmware fixes for every model.

    ``roles``: protocol-neutral role -> e-manual register name; ``state_roles``: what the per-cycle
    state read decodes (all inside ``state_block``); ``state_block`` / ``command_block``: (address,
    length) of the block read per servo per cycle and of the block one sync write sends (goal
    position and goal speed); ``firmware_version``: emulated (the e-manual gives none; Realtime
    Tick needs P1 firmware >= 40).
    """

    registers: Callable[[str], list[Register]]
    roles: Mapping[str, str]
    state_roles: tuple[str, ...]
    state_block: tuple[int, int]
    command_block: tuple[int, int]
    size: int
    speed_unit_rpm: float
    firmware_version: int


P1_LAYOUT = Layout(
    registers=p1_registers,
    roles={"min_position_limit": "cw_angle_limit", "max_position_limit": "ccw_angle_limit",
           "goal_speed": "moving_speed", "alarm_shutdown": "shutdown"},
    state_roles=("torque_limit", "present_position", "present_speed", "present_load", "present_voltage",
                 "present_temperature"),
    state_block=(34, 10), command_block=(30, 4), size=74, speed_unit_rpm=0.114, firmware_version=41)

P2_LAYOUT = Layout(
    registers=p2_registers,
    roles={"goal_speed": "profile_velocity", "present_speed": "present_velocity",
           "present_voltage": "present_input_voltage", "alarm_shutdown": "shutdown"},
    state_roles=("moving", "present_load", "present_speed", "present_position", "present_voltage",
                 "present_temperature"),
    state_block=(122, 25), command_block=(112, 8), size=147, speed_unit_rpm=0.229, firmware_version=46)
