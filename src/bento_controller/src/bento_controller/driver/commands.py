"""Joint commands to per-servo goals: the command modes, limits, the velocity watchdog and alarm latch-out.

The servos run in joint mode, so every command ends up as a Goal Position inside the joint's limits
plus a goal speed (Moving Speed on Protocol 1.0, Profile Velocity on 2.0), as brachIOplexus does it:

* POSITION: goal = the clamped target, at the joint's default speed.
* VELOCITY: goal = the present position plus |v| x ``velocity_horizon`` (rounded up, plus one tick
  for the encoder's rounding) in v's direction, clipped to the limits, at |v|; recomputed from the
  present position every cycle, so the joint runs on at |v| while the bus loop runs and stops on its
  own within the horizon when it stalls (a frozen process runs no watchdog). v = 0 holds the present
  position. The command expires after the watchdog timeout and the joint then holds where it is.
* POSITION_VELOCITY: goal = the clamped target at the clamped |v|.

POSITION and POSITION_VELOCITY goals are bounded without a horizon: the goal is the position the
command named, so a stalled driver leaves the joint going where it was told to and stopping there.

A goal speed of 0 means "full speed, no control" to the firmware, so it is never produced. A command
that is malformed in any part is rejected whole, so bad input never moves a joint.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Sequence

from bento_controller.config import ArmConfig, JointConfig
from bento_controller.control_table import RAD_PER_TICK
from bento_controller.units import rad_to_ticks, speed_to_units, ticks_to_rad

# bento_controller/JointCommand mode constants (the message is the contract; the core cannot import it).
POSITION = 0
VELOCITY = 1
POSITION_VELOCITY = 2
MODE_NAMES = {POSITION: "POSITION", VELOCITY: "VELOCITY", POSITION_VELOCITY: "POSITION_VELOCITY"}
# What a joint does when no command drives it: stay at a fixed goal.
HOLD = 3


class CommandRejectedError(ValueError):
    """A JointCommand that is not applied at all; the message says why."""


@dataclass(frozen=True)
class JointRequest:
    index: int
    mode: int
    position: float
    velocity: float


def parse_command(arm: ArmConfig, names: Sequence[str], modes: Sequence[int], positions: Sequence[float],
                  velocities: Sequence[float]) -> list[JointRequest]:
    """Validate a JointCommand's parallel arrays; raises CommandRejectedError naming the first problem.

    ``position`` may be empty when no entry is POSITION/POSITION_VELOCITY, and ``velocity`` when no
    entry is VELOCITY/POSITION_VELOCITY; otherwise every array has one entry per name.
    """
    count = len(names)
    if count == 0:
        raise CommandRejectedError("the command names no joints")
    if len(modes) != count:
        raise CommandRejectedError(f"{len(modes)} modes for {count} names")
    unknown_modes = sorted({int(m) for m in modes if int(m) not in MODE_NAMES})
    if unknown_modes:
        raise CommandRejectedError(f"unknown mode(s) {unknown_modes}")
    needs_position = any(int(m) != VELOCITY for m in modes)
    needs_velocity = any(int(m) != POSITION for m in modes)
    for label, values, needed in (("position", positions, needs_position),
                                  ("velocity", velocities, needs_velocity)):
        if len(values) != count and (needed or len(values) != 0):
            raise CommandRejectedError(f"{len(values)} {label} entries for {count} names")
        bad = [names[i] for i, v in enumerate(values) if not math.isfinite(v)]
        if bad:
            raise CommandRejectedError(f"non-finite {label} for {', '.join(bad)}")
    known = set(arm.names)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise CommandRejectedError(f"unknown joint(s) {', '.join(unknown)} (known: {', '.join(arm.names)})")
    if len(set(names)) != count:
        raise CommandRejectedError("a joint is named more than once")
    index = {n: i for i, n in enumerate(arm.names)}
    return [
        JointRequest(index[name], int(modes[k]), float(positions[k]) if len(positions) else 0.0,
                     float(velocities[k]) if len(velocities) else 0.0)
        for k, name in enumerate(names)
    ]


@dataclass
class JointGoal:
    """What one joint is doing: its mode, its goal and speed in register units, and for how long."""

    mode: int = HOLD
    goal: int | None = None
    speed: int = 1
    velocity: float = 0.0  # the VELOCITY command's joint velocity [rad/s]
    velocity_stamp: float = 0.0
    latched: bool = False


class CommandState:
    """The goal of every joint, shared by the command callbacks and the bus thread (thread-safe).

    ``targets()`` is called once per bus cycle with the present positions; it expires stale VELOCITY
    commands and resolves holds. A latched (alarmed) joint is pinned to where it was when the alarm
    came and ignores commands until ``release()``.
    """

    def __init__(self, arm: ArmConfig, speed_unit: float, max_speed_units: int, watchdog_timeout: float):
        self._lock = threading.Lock()
        self.arm = arm
        self.speed_unit = speed_unit
        self.max_speed_units = max_speed_units
        self.watchdog_timeout = watchdog_timeout
        self.goals = [JointGoal(speed=self._units(j, j.default_speed)) for j in arm.joints]
        self.rejected = 0
        self.last_rejection = ""
        self.watchdog_expiries = 0

    # -- conversions ----------------------------------------------------------------------------
    def _units(self, joint: JointConfig, speed: float) -> int:
        cap = speed_to_units(joint.max_velocity, self.speed_unit, self.max_speed_units)
        return speed_to_units(min(abs(speed), joint.max_velocity), self.speed_unit, cap)

    @staticmethod
    def _clamp(joint: JointConfig, ticks: int) -> int:
        return max(joint.min, min(joint.max, int(ticks)))

    def _target_ticks(self, joint: JointConfig, angle: float) -> int:
        return self._clamp(joint, rad_to_ticks(angle, joint.direction, joint.offset))

    # -- commands -------------------------------------------------------------------------------
    def submit(self, names: Sequence[str], modes: Sequence[int], positions: Sequence[float],
               velocities: Sequence[float], now: float, present: Sequence[int | None]) -> list[str]:
        """Apply a JointCommand; returns the names it could not drive (latched by an alarm).

        Raises CommandRejectedError (and counts it) when any part of the command is invalid.
        """
        with self._lock:
            try:
                requests = parse_command(self.arm, names, modes, positions, velocities)
            except CommandRejectedError as exc:
                self.rejected += 1
                self.last_rejection = str(exc)
                raise
            latched = []
            for request in requests:
                goal = self.goals[request.index]
                joint = self.arm.joints[request.index]
                if goal.latched:
                    latched.append(joint.name)
                    continue
                self._apply(goal, joint, request, now, present[request.index])
            return latched

    def _apply(self, goal: JointGoal, joint: JointConfig, request: JointRequest, now: float,
               present: int | None) -> None:
        if request.mode == POSITION:
            goal.mode, goal.goal = POSITION, self._target_ticks(joint, request.position)
            goal.speed = self._units(joint, joint.default_speed)
        elif request.mode == POSITION_VELOCITY:
            goal.mode, goal.goal = POSITION_VELOCITY, self._target_ticks(joint, request.position)
            goal.speed = self._units(joint, request.velocity)
        elif request.velocity == 0.0:
            self._hold(goal, joint, present, self._units(joint, joint.default_speed))
        else:
            goal.mode, goal.velocity = VELOCITY, request.velocity
            goal.speed = self._units(joint, request.velocity)
            goal.velocity_stamp = now
            self._lead(goal, joint, present)

    def _lead(self, goal: JointGoal, joint: JointConfig, present: int | None) -> None:
        """A VELOCITY goal: |v| x the horizon ahead of ``present`` (kept as it was if there is none)."""
        if present is None:
            return
        speed = min(abs(goal.velocity), joint.max_velocity)
        lead = math.ceil(speed * self.arm.bus.velocity_horizon / RAD_PER_TICK) + 1
        ticks_up = goal.velocity * joint.direction > 0
        goal.goal = self._clamp(joint, present + lead if ticks_up else present - lead)

    def _hold(self, goal: JointGoal, joint: JointConfig, present: int | None, speed: int) -> None:
        goal.mode = HOLD
        goal.goal = None if present is None else self._clamp(joint, present)
        goal.speed = speed

    def hold(self, present: Sequence[int | None], speed: float | None = None) -> None:
        """Every joint holds its present position (at ``speed`` rad/s, default: its default speed)."""
        with self._lock:
            for goal, joint, ticks in zip(self.goals, self.arm.joints, present):
                self._hold(goal, joint, ticks, self._units(joint, joint.default_speed if speed is None
                                                                  else speed))

    def latch(self, index: int, present: int | None) -> None:
        """An alarm: pin the joint where it is and stop taking commands for it."""
        with self._lock:
            goal, joint = self.goals[index], self.arm.joints[index]
            if not goal.latched:
                goal.latched = True
                self._hold(goal, joint, present, self._units(joint, joint.default_speed))

    def release(self, index: int) -> None:
        """The alarm has cleared: the joint keeps holding and takes commands again."""
        with self._lock:
            self.goals[index].latched = False

    def targets(self, now: float, present: Sequence[int | None]) -> list[tuple[int, int] | None]:
        """(goal ticks, speed units) per joint for this cycle's sync write; None = nothing to send yet."""
        with self._lock:
            out: list[tuple[int, int] | None] = []
            for goal, joint, ticks in zip(self.goals, self.arm.joints, present):
                if goal.mode == VELOCITY and now - goal.velocity_stamp > self.watchdog_timeout:
                    self.watchdog_expiries += 1
                    self._hold(goal, joint, ticks, self._units(joint, joint.default_speed))
                if goal.mode == VELOCITY:
                    self._lead(goal, joint, ticks)
                if goal.mode == HOLD and goal.goal is None and ticks is not None:
                    goal.goal = self._clamp(joint, ticks)
                out.append(None if goal.goal is None else (goal.goal, goal.speed))
            return out

    def reached(self, index: int, present: int | None) -> bool:
        """Whether the joint is within its tolerance of its goal."""
        goal, joint = self.goals[index], self.arm.joints[index]
        if goal.goal is None or present is None:
            return False
        error = ticks_to_rad(present, joint.direction) - ticks_to_rad(goal.goal, joint.direction)
        return abs(error) <= joint.tolerance

    def mode_name(self, index: int) -> str:
        mode = self.goals[index].mode
        return "HOLD" if mode == HOLD else MODE_NAMES[mode]

    def reconfigure(self, arm: ArmConfig, present: Sequence[int | None]) -> None:
        """New limits/speeds for the same joints: every joint holds, latches are kept."""
        with self._lock:
            latched = [g.latched for g in self.goals]
            self.arm = arm
            self.watchdog_timeout = arm.bus.watchdog_timeout
            self.goals = [JointGoal(latched=flag) for flag in latched]
            for goal, joint, ticks in zip(self.goals, arm.joints, present):
                self._hold(goal, joint, ticks, self._units(joint, joint.default_speed))
