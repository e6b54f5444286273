"""A Bento joint of the virtual subject's arm: bento_controller's simulated MX servo, in joint units.

The Bento driver runs its servos in joint mode. A VELOCITY command sets the goal to the joint limit in
the command's direction at that speed (0 holds the present position); a POSITION command sets a goal at
a given speed. This adapter issues exactly those register writes to ``bento_controller.servo_model``'s
``SimulatedServo`` and reads its position back in radians, so the synthesized elbow moves the way the
emulated arm does.
"""

from __future__ import annotations

from bento_controller.config import JointConfig
from bento_controller.emulator.servo_model import SimulatedServo
from bento_controller.units import rad_s_per_unit, rad_to_ticks, speed_to_units, ticks_to_rad


class JointServo:
    """One joint of an arm configuration driven through a simulated servo."""

    def __init__(self, joint: JointConfig, position: float) -> None:
        self.joint = joint
        start = min(max(rad_to_ticks(position, joint.direction, joint.offset), joint.min), joint.max)
        self.servo = SimulatedServo(
            joint.model, servo_id=joint.id, min_position=joint.min, max_position=joint.max, position=start
        )
        self.servo.set_torque(True)
        self._unit = rad_s_per_unit(self.servo.table)
        self._max_units = int(joint.max_velocity / self._unit)
        self._velocity = 0.0

    @property
    def position(self) -> float:
        """Joint angle [rad] (the servo's continuous position, before encoder rounding)."""
        return float(ticks_to_rad(self.servo.position, self.joint.direction, self.joint.offset))

    @property
    def velocity(self) -> float:
        """Joint velocity over the last advance [rad/s]."""
        return self._velocity

    def command_velocity(self, velocity: float) -> None:
        """Move toward the limit in the direction of ``velocity`` at |velocity|; 0 holds."""
        units = speed_to_units(velocity, self._unit, self._max_units)
        if velocity == 0.0:
            self.servo.set_goal(self.servo.present_position, self._max_units)
            return
        increasing = (velocity > 0) == (self.joint.direction > 0)
        self.servo.set_goal(self.joint.max if increasing else self.joint.min, units)

    def command_position(self, goal: float, speed: float) -> None:
        """Go to ``goal`` [rad] (clamped to the limits) at ``speed`` [rad/s]."""
        ticks = min(
            max(rad_to_ticks(goal, self.joint.direction, self.joint.offset), self.joint.min), self.joint.max
        )
        self.servo.set_goal(ticks, speed_to_units(speed, self._unit, self._max_units))

    def advance(self, dt: float) -> float:
        """Move for ``dt`` seconds; returns the new joint angle [rad]."""
        before = self.position
        self.servo.advance(dt)
        after = self.position
        self._velocity = (after - before) / dt
        return after
