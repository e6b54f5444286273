"""The emulator's run-time signal control as the node's services offer it, checked and answered here.

Each request is answered (success, message), so a wrong one is refused with a reason and tested
without ROS.
"""

from __future__ import annotations

from typing import Sequence

from delsys_trigno.emulator.trigno_sim import TrignoSim


def set_activation(sim: TrignoSim, sensors: Sequence[int], levels: Sequence[float]) -> tuple[bool, str]:
    """The ~set_activation request: one level in [0, 1] per sensor."""
    if len(sensors) != len(levels):
        return False, "sensors and levels differ in length"
    try:
        sim.set_activation({int(s): float(v) for s, v in zip(sensors, levels)})
    except ValueError as exc:
        return False, str(exc)
    return True, f"activation set for sensors {list(sensors)}"


def set_roll(sim: TrignoSim, sensor: int, roll: float, release: bool) -> tuple[bool, str]:
    """The ~set_roll request: hold a sensor's roll [rad], or give it back to the roll profile."""
    if not 1 <= sensor <= len(sim.sensors):
        return False, f"sensor {sensor} out of 1..{len(sim.sensors)}"
    sim.set_roll(sensor, None if release else roll)
    return True, "roll released" if release else f"roll held at {roll:.3f} rad"
