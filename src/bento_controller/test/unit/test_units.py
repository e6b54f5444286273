from __future__ import annotations

import math

import pytest

from bento_controller import control_table
from bento_controller.units import (
    load_fraction,
    rad_s_per_unit,
    rad_to_ticks,
    speed_to_units,
    ticks_to_rad,
    units_to_speed,
)

P1 = control_table.get_table("MX-64", 1.0)
P2 = control_table.get_table("MX-64", 2.0)


def test_ticks_to_rad_centre_and_half_turn() -> None:
    assert ticks_to_rad(2048) == 0.0
    assert ticks_to_rad(3072) == pytest.approx(math.pi / 2)
    assert ticks_to_rad(1024) == pytest.approx(-math.pi / 2)
    assert ticks_to_rad(0) == pytest.approx(-math.pi)


def test_direction_and_offset_round_trip() -> None:
    assert ticks_to_rad(3072, direction=-1, offset=0.5) == pytest.approx(0.5 - math.pi / 2)
    for ticks in (0, 790, 2048, 2570, 4095):
        for direction, offset in ((1, 0.0), (-1, 0.0), (1, -0.3), (-1, 1.2)):
            assert rad_to_ticks(ticks_to_rad(ticks, direction, offset), direction, offset) == ticks


def test_speed_units_per_firmware() -> None:
    assert rad_s_per_unit(P1) == pytest.approx(0.114 * 2 * math.pi / 60)
    assert rad_s_per_unit(P2) == pytest.approx(0.229 * 2 * math.pi / 60)
    # brachIOplexus' default shoulder Vmax, 67 units, is 0.80 rad/s.
    assert units_to_speed(67, rad_s_per_unit(P1)) == pytest.approx(0.80, abs=0.005)
    assert speed_to_units(0.80, rad_s_per_unit(P1), 1023) == 67
    assert units_to_speed(-10, rad_s_per_unit(P2), direction=-1) == pytest.approx(10 * rad_s_per_unit(P2))


@pytest.mark.parametrize("speed", [0.0, 1e-9, -1e-6, 0.005])
def test_speed_never_zero(speed: float) -> None:
    assert speed_to_units(speed, rad_s_per_unit(P1), 1023) == 1


def test_speed_clamped_to_cap() -> None:
    unit = rad_s_per_unit(P1)
    assert speed_to_units(50.0, unit, 150) == 150
    assert speed_to_units(-50.0, unit, 150) == 150
    assert speed_to_units(float("inf"), unit, 150) == 150


@pytest.mark.parametrize("raw, expected", [(0, 0.0), (100, 0.1), (1023, 1.0), (1024, 0.0), (1124, -0.1),
                                           (2047, -1.0)])
def test_load_sign_p1(raw: int, expected: float) -> None:
    # Bit 10 set = CW = negative; 1024 is zero load, not -0 off by one.
    assert load_fraction(P1, raw) == pytest.approx(expected, abs=0.0011)
    assert load_fraction(P1, raw, direction=-1) == pytest.approx(-expected, abs=0.0011)


def test_present_speed_sign_p1_and_p2() -> None:
    assert P1.decode_speed(1024 + 30) == -30
    assert P1.decode_speed(30) == 30
    assert P2.decode_speed((-30) & 0xFFFFFFFF) == -30
