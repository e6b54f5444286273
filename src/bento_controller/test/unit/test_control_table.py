"""Control-table facts checked against the ROBOTIS e-manual values."""

from __future__ import annotations

import pytest

from bento_controller import control_table as ct
from bento_controller import servo_errors as se


@pytest.mark.parametrize(
    ("model", "protocol", "number"),
    [
        ("MX-28", 1.0, 29),
        ("MX-64", 1.0, 310),
        ("MX-106", 1.0, 320),
        ("MX-28", 2.0, 30),
        ("MX-64", 2.0, 311),
        ("MX-106", 2.0, 321),
    ],
)
def test_model_numbers(model, protocol, number):
    table = ct.get_table(model, protocol)
    assert table.model_number == number
    assert ct.table_for_model_number(number) is table


# name address size of each register, as the e-manual pages list them.
EMANUAL = {
    ("MX-64", 1.0): """
    model_number 0 2, id 3 1, baud_rate 4 1, return_delay_time 5 1, cw_angle_limit 6 2,
    ccw_angle_limit 8 2, temperature_limit 11 1, max_torque 14 2, alarm_led 17 1, shutdown 18 1,
    torque_enable 24 1, led 25 1, goal_position 30 2, moving_speed 32 2, torque_limit 34 2,
    present_position 36 2, present_speed 38 2, present_load 40 2, present_voltage 42 1,
    present_temperature 43 1, moving 46 1, goal_acceleration 73 1
""",
    ("MX-28", 2.0): """
    model_number 0 2, id 7 1, return_delay_time 9 1, operating_mode 11 1,
    max_position_limit 48 4, min_position_limit 52 4, shutdown 63 1, torque_enable 64 1,
    hardware_error_status 70 1, goal_velocity 104 4, profile_velocity 112 4, goal_position 116 4,
    moving 122 1, present_load 126 2, present_velocity 128 4, present_position 132 4,
    present_input_voltage 144 2, present_temperature 146 1
""",
}


@pytest.mark.parametrize(("model", "protocol"), sorted(EMANUAL))
def test_addresses_match_emanual(model, protocol):
    t = ct.get_table(model, protocol)
    for entry in EMANUAL[(model, protocol)].replace("\n", " ").split(","):
        name, address, size = entry.split()
        assert (t.address(name), t.item_size(name)) == (int(address), int(size)), name


def test_p1_roles_blocks_and_defaults():
    t = ct.get_table("MX-64", 1.0)
    assert t["min_position_limit"] is t["cw_angle_limit"]
    assert t["goal_speed"] is t["moving_speed"]
    assert t.state_block == (34, 10)
    assert t.command_block == (30, 4)
    assert t["shutdown"].default == 36 and t["return_delay_time"].default == 250
    assert "current" in t and "current" not in ct.get_table("MX-28", 1.0)


def test_p2_roles_and_units():
    t = ct.get_table("MX-28", 2.0)
    assert t["goal_speed"] is t["profile_velocity"]
    assert t["present_speed"] is t["present_velocity"]
    assert ct.get_table("MX-64", 2.0)["present_load"].name == "present_current"
    assert t.speed_unit_rpm == pytest.approx(0.229)
    assert ct.get_table("MX-28", 1.0).speed_unit_rpm == pytest.approx(0.114)


@pytest.mark.parametrize("model", ct.MODELS)
@pytest.mark.parametrize("protocol", ct.PROTOCOLS)
def test_blocks_hold_their_roles_and_registers_do_not_overlap(model, protocol):
    t = ct.get_table(model, protocol)
    for role in ct.STATE_ROLES[protocol]:
        t.offset_in_state(role)
    regs = sorted({r.address: r for r in t.registers.values()}.values(), key=lambda r: r.address)
    for a, b in zip(regs, regs[1:]):
        assert a.end <= b.address, (a.name, b.name)
    assert regs[-1].end <= t.size
    start, length = t.command_block
    assert t["goal_position"].address >= start and t["goal_position"].end <= start + length
    assert t["goal_speed"].address >= start and t["goal_speed"].end <= start + length


def test_command_and_state_layout():
    p1 = ct.get_table("MX-106", 1.0)
    assert p1.encode_command(0x0123, 0x0045) == bytes([0x23, 0x01, 0x45, 0x00])
    p2 = ct.get_table("MX-106", 2.0)
    assert p2.encode_command(2048, 100) == bytes([100, 0, 0, 0, 0x00, 0x08, 0, 0])
    block = bytes([0xFF, 0x03, 0x00, 0x08, 0x05, 0x04, 0x10, 0x04, 0x78, 0x28])
    state = p1.decode_state(block)
    assert state == {
        "torque_limit": 1023,
        "present_position": 2048,
        "present_speed": 0x405,
        "present_load": 0x410,
        "present_voltage": 120,
        "present_temperature": 40,
    }
    assert p1.decode_speed(state["present_speed"]) == -5
    assert p1.decode_load(state["present_load"]) == pytest.approx(-0.016)
    with pytest.raises(ValueError):
        p1.decode_state(block[:-1])


def test_p1_sign_bit_10():
    assert ct.decode_p1_signed(0) == 0
    assert ct.decode_p1_signed(1023) == 1023
    assert ct.decode_p1_signed(1024) == 0
    assert ct.decode_p1_signed(1025) == -1
    assert ct.decode_p1_signed(2047) == -1023
    for v in (-1023, -1, 0, 1, 500, 1023):
        assert ct.decode_p1_signed(ct.encode_p1_signed(v)) == v
    assert ct.encode_p1_signed(-5000) == 2047


def test_p2_signed_values():
    t = ct.get_table("MX-28", 2.0)
    assert t.decode_speed(0xFFFFFFFF) == -1
    assert t.encode_speed(-1) == 0xFFFFFFFF
    assert t.decode_load(t.encode_load(-0.25)) == pytest.approx(-0.25)
    t64 = ct.get_table("MX-64", 2.0)
    assert t64.decode_load(t64.encode_load(0.5)) == pytest.approx(0.5, abs=1e-3)


def test_error_bits():
    assert se.describe_p1_error(0x24) == ["overheating", "overload"]
    assert se.describe_p1_error(0x7F) == [
        "input voltage",
        "angle limit",
        "overheating",
        "range",
        "checksum",
        "overload",
        "instruction",
    ]
    assert se.describe_p2_error(0x83) == ["hardware alert", "crc"]
    assert se.describe_hardware_error(52) == ["overheating", "electrical shock", "overload"]


def test_baud_registers():
    assert ct.baud_from_register(1.0, 1) == 1000000
    assert ct.baud_from_register(1.0, 34) == 57143
    assert ct.baud_to_register(1.0, 1000000) == 1
    assert ct.baud_to_register(1.0, 57600) == 34
    assert ct.baud_to_register(2.0, 1000000) == 3
    assert ct.baud_from_register(2.0, 1) == 57600
    with pytest.raises(ValueError):
        ct.baud_to_register(2.0, 1234)


def test_model_names_and_errors():
    assert ct.normalize_model("mx64") == "MX-64"
    assert ct.normalize_model("MX-106T") == "MX-106"
    assert ct.normalize_model("MX-28(2.0)") == "MX-28"
    with pytest.raises(ValueError, match="unknown servo model"):
        ct.get_table("AX-12", 1.0)
    with pytest.raises(ValueError, match="protocol"):
        ct.get_table("MX-28", 3)
    with pytest.raises(KeyError, match="torque_limit"):
        ct.get_table("MX-28", 2.0)["torque_limit"]
    with pytest.raises(ValueError):
        ct.table_for_model_number(12)
