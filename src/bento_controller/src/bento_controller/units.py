"""Conversions between servo register units and joint units (rad, rad/s).

Joint angle = direction * (ticks - center) * 2 pi / ticks_per_rev + offset, so a configuration can
flip a joint (direction -1) or move its zero (offset) without touching the servo. The register
scales (encoder resolution, speed unit per firmware) come from ``control_table``.
"""

from __future__ import annotations

import math

from bento_controller import control_table


def rad_s_per_unit(table: control_table.ControlTable) -> float:
    """Joint speed of one Moving Speed / Profile Velocity unit of this firmware [rad/s]."""
    return table.speed_unit_rpm * 2.0 * math.pi / 60.0


def ticks_to_rad(ticks: float, direction: int = 1, offset: float = 0.0) -> float:
    return direction * (ticks - control_table.CENTER_TICK) * control_table.RAD_PER_TICK + offset


def rad_to_ticks(angle: float, direction: int = 1, offset: float = 0.0) -> int:
    """Nearest tick of a joint angle (not clamped: the caller clamps to the joint's limits)."""
    return round((angle - offset) / (direction * control_table.RAD_PER_TICK) + control_table.CENTER_TICK)


def speed_to_units(speed: float, unit: float, max_units: int) -> int:
    """Goal speed register value for |speed| [rad/s] at ``unit`` rad/s per unit, in [1, max_units].

    Zero means "as fast as the servo can, no speed control" on both firmware families, so the
    smallest value ever produced is 1, whatever was asked for.
    """
    units = round(abs(speed) / unit) if math.isfinite(speed) else max_units
    return max(1, min(units, max(1, max_units)))


def units_to_speed(units: float, unit: float, direction: int = 1) -> float:
    """Signed present speed in register units to joint speed [rad/s]."""
    return direction * units * unit


def load_fraction(table: control_table.ControlTable, raw: int, direction: int = 1) -> float:
    """Present Load register value as a signed fraction of full torque in the joint's direction.

    The register can read slightly above 100 % (1023 units of 0.1 %), so the result is clipped to
    [-1, 1] to keep the JointState effort a true fraction.
    """
    return max(-1.0, min(1.0, direction * table.decode_load(raw)))
