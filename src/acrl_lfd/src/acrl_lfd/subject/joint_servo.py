"""The virtual subject's Bento: bento_controller's simulated MX servos, commanded by the driver's own code.

The Bento driver turns every JointCommand into per-servo goals with ``bento_controller.driver.commands``'s
``CommandState`` (VELOCITY: a goal |v| x the horizon ahead in the command's direction, refreshed every
cycle, at |v|; 0 holds the present position; POSITION: the clamped target at the joint's default speed)
and writes them to the servos every bus cycle.
This arm submits its commands to the same ``CommandState`` and writes the goals it gives to
``bento_controller.emulator.servo_model``'s ``SimulatedServo``, so the synthesized elbow moves exactly as the
driver would move it, and a change of the driver's command semantics reaches the subject too.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from bento_controller import control_table
from bento_controller.config import ArmConfig
from bento_controller.driver.commands import POSITION, VELOCITY, CommandState
from bento_controller.emulator.servo_model import SimulatedServo
from bento_controller.units import rad_s_per_unit, rad_to_ticks, ticks_to_rad


class SimulatedArm:
    """The joints ``names`` of an arm configuration on simulated servos, starting at ``start`` [rad].

    Joints of the configuration that are not simulated report no position, so the command state never
    gives them a goal.
    """

    def __init__(self, arm: ArmConfig, names: Sequence[str], start: Mapping[str, float]) -> None:
        self.arm = arm
        self.index = {name: k for k, name in enumerate(arm.names)}
        self.servos: dict[str, SimulatedServo] = {}
        for name in names:
            joint = arm.joint(name)
            ticks = min(max(rad_to_ticks(start[name], joint.direction, joint.offset), joint.min), joint.max)
            servo = SimulatedServo(
                joint.model, servo_id=joint.id, protocol=arm.bus.protocol, min_position=joint.min,
                max_position=joint.max, position=ticks,
            )
            servo.set_torque(True)
            self.servos[name] = servo
        # The speed unit and goal-speed ceiling the driver's bus loop gives its command state.
        reference = control_table.get_table(arm.joints[0].model, arm.bus.protocol)
        self.commands = CommandState(arm, rad_s_per_unit(reference), reference.goal_speed_limit,
                                     arm.bus.watchdog_timeout)
        self._velocity = dict.fromkeys(self.servos, 0.0)

    def position(self, name: str) -> float:
        """Joint angle [rad] (the servo's continuous position, before encoder rounding)."""
        joint = self.arm.joint(name)
        return float(ticks_to_rad(self.servos[name].position, joint.direction, joint.offset))

    def velocity(self, name: str) -> float:
        """Joint velocity over the last advance [rad/s]."""
        return self._velocity[name]

    def _present(self) -> list:
        present: list = [None] * len(self.arm.names)
        for name, servo in self.servos.items():
            present[self.index[name]] = servo.present_position
        return present

    def command(self, velocities: Mapping[str, float], positions: Mapping[str, float], now: float) -> None:
        """One JointCommand: VELOCITY [rad/s] for the joints in ``velocities``, POSITION [rad] for others."""
        names = [*velocities, *positions]
        modes = [VELOCITY] * len(velocities) + [POSITION] * len(positions)
        values_v = [float(v) for v in velocities.values()] + [0.0] * len(positions)
        values_p = [0.0] * len(velocities) + [float(p) for p in positions.values()]
        self.commands.submit(names, modes, values_p, values_v, now, self._present())

    def advance(self, now: float, dt: float) -> None:
        """Write the command state's goals to the servos, as a bus cycle does, then move them ``dt`` s."""
        targets = self.commands.targets(now, self._present())
        for name, servo in self.servos.items():
            target = targets[self.index[name]]
            if target is not None:
                servo.set_goal(*target)
            before = self.position(name)
            servo.advance(dt)
            self._velocity[name] = (self.position(name) - before) / dt
