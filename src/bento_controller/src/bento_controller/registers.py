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


# Factory values that differ by model (the tables below name them in braces).
P1_MODEL_VALUES: Mapping[str, Mapping[str, int]] = {
    "model_number": {"MX-28": 29, "MX-64": 310, "MX-106": 320},
}
P2_MODEL_VALUES: Mapping[str, Mapping[str, int]] = {
    "model_number": {"MX-28": 30, "MX-64": 311, "MX-106": 321},
    "velocity_limit": {"MX-28": 380, "MX-64": 435, "MX-106": 360},
    "current_limit": {"MX-64": 1941, "MX-106": 2047},
}

# The e-manual's control tables. item: E = EEPROM, R = read-only, RW = read/write; sign: s = two's
# complement; default: the factory value, "-" where the servo sets it.
P1_TABLE = """
addr size  item  sign default          name                        models (all if empty)
   0    2  ER    u    {model_number}   model_number
   2    1  ER    u    -                firmware_version
   3    1  ERW   u    1                id
   4    1  ERW   u    34               baud_rate
   5    1  ERW   u    250              return_delay_time
   6    2  ERW   u    0                cw_angle_limit
   8    2  ERW   u    4095             ccw_angle_limit
  11    1  ERW   u    80               temperature_limit
  12    1  ERW   u    60               min_voltage_limit
  13    1  ERW   u    240              max_voltage_limit
  14    2  ERW   u    1023             max_torque
  16    1  ERW   u    2                status_return_level
  17    1  ERW   u    36               alarm_led
  18    1  ERW   u    36               shutdown
  20    2  ERW   u    0                multi_turn_offset
  22    1  ERW   u    1                resolution_divider
  24    1  RW    u    0                torque_enable
  25    1  RW    u    0                led
  26    1  RW    u    0                d_gain
  27    1  RW    u    0                i_gain
  28    1  RW    u    32               p_gain
  30    2  RW    u    -                goal_position
  32    2  RW    u    0                moving_speed
  34    2  RW    u    -                torque_limit
  36    2  R     u    -                present_position
  38    2  R     u    0                present_speed
  40    2  R     u    0                present_load
  42    1  R     u    -                present_voltage
  43    1  R     u    -                present_temperature
  44    1  R     u    0                registered
  46    1  R     u    0                moving
  47    1  RW    u    0                lock
  48    2  RW    u    0                punch
  50    2  R     u    0                realtime_tick
  68    2  RW    u    2048             current                     MX-64,MX-106
  70    1  RW    u    0                torque_control_mode_enable  MX-64,MX-106
  71    2  RW    u    0                goal_torque                 MX-64,MX-106
  73    1  RW    u    0                goal_acceleration
"""

P2_TABLE = """
addr size  item  sign default          name                        models (all if empty)
   0    2  ER    u    {model_number}   model_number
   2    4  ER    u    0                model_information
   6    1  ER    u    -                firmware_version
   7    1  ERW   u    1                id
   8    1  ERW   u    1                baud_rate
   9    1  ERW   u    250              return_delay_time
  10    1  ERW   u    0                drive_mode
  11    1  ERW   u    3                operating_mode
  12    1  ERW   u    255              secondary_id
  13    1  ERW   u    2                protocol_type
  20    4  ERW   s    0                homing_offset
  24    4  ERW   u    10               moving_threshold
  31    1  ERW   u    80               temperature_limit
  32    2  ERW   u    160              max_voltage_limit
  34    2  ERW   u    95               min_voltage_limit
  36    2  ERW   u    885              pwm_limit
  38    2  ERW   u    {current_limit}  current_limit               MX-64,MX-106
  40    4  ERW   u    32767            acceleration_limit
  44    4  ERW   u    {velocity_limit} velocity_limit
  48    4  ERW   u    4095             max_position_limit
  52    4  ERW   u    0                min_position_limit
  63    1  ERW   u    52               shutdown
  64    1  RW    u    0                torque_enable
  65    1  RW    u    0                led
  68    1  RW    u    2                status_return_level
  69    1  R     u    0                registered_instruction
  70    1  R     u    0                hardware_error_status
  76    2  RW    u    1920             velocity_i_gain
  78    2  RW    u    100              velocity_p_gain
  80    2  RW    u    0                position_d_gain
  82    2  RW    u    0                position_i_gain
  84    2  RW    u    850              position_p_gain
  88    2  RW    u    0                feedforward_2nd_gain
  90    2  RW    u    0                feedforward_1st_gain
  98    1  RW    u    0                bus_watchdog
 100    2  RW    s    0                goal_pwm
 102    2  RW    s    0                goal_current                MX-64,MX-106
 104    4  RW    s    0                goal_velocity
 108    4  RW    u    0                profile_acceleration
 112    4  RW    u    0                profile_velocity
 116    4  RW    u    -                goal_position
 120    2  R     u    0                realtime_tick
 122    1  R     u    0                moving
 123    1  R     u    0                moving_status
 124    2  R     s    0                present_pwm
 126    2  R     s    0                present_current             MX-64,MX-106
 126    2  R     s    0                present_load                MX-28
 128    4  R     s    0                present_velocity
 132    4  R     s    -                present_position
 136    4  R     s    0                velocity_trajectory
 140    4  R     s    0                position_trajectory
 144    2  R     u    -                present_input_voltage
 146    1  R     u    -                present_temperature
"""


def parse_table(table: str, model: str, values: Mapping[str, Mapping[str, int]]) -> list[Register]:
    """The registers ``model`` has, from one of the tables above."""
    registers = []
    for line in table.strip().splitlines()[1:]:
        address, size, item, sign, default, name, *models = line.split()
        if models and model not in models[0].split(","):
            continue
        if default == "-":
            value = None
        elif default.startswith("{"):
            value = values[default.strip("{}")][model]
        else:
            value = int(default)
        registers.append(Register(name, int(address), int(size), writable="W" in item, eeprom="E" in item,
                                  default=value, signed=sign == "s"))
    return registers


def p1_registers(model: str) -> list[Register]:
    return parse_table(P1_TABLE, model, P1_MODEL_VALUES)


def p2_registers(model: str) -> list[Register]:
    return parse_table(P2_TABLE, model, P2_MODEL_VALUES)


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


# Protocol-neutral role -> e-manual register name.
P1_ROLES = {"min_position_limit": "cw_angle_limit", "max_position_limit": "ccw_angle_limit",
            "goal_speed": "moving_speed", "alarm_shutdown": "shutdown"}
P2_ROLES = {"goal_speed": "profile_velocity", "present_speed": "present_velocity",
            "present_voltage": "present_input_voltage", "alarm_shutdown": "shutdown"}
# What the per-cycle state read decodes, in the order of the block.
P1_STATE_ROLES = ("torque_limit", "present_position", "present_speed", "present_load", "present_voltage",
                  "present_temperature")
P2_STATE_ROLES = ("moving", "present_load", "present_speed", "present_position", "present_voltage",
                  "present_temperature")

#                  registers     roles     state roles     state block command block size rpm/unit firmware
P1_LAYOUT = Layout(p1_registers, P1_ROLES, P1_STATE_ROLES, (34, 10), (30, 4), 74, 0.114, 41)
P2_LAYOUT = Layout(p2_registers, P2_ROLES, P2_STATE_ROLES, (122, 25), (112, 8), 147, 0.229, 46)
