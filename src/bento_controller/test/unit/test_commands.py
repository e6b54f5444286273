from __future__ import annotations

import math
import os
import re

import pytest

from bento_controller import control_table
from bento_controller.config import load_arm_config
from bento_controller.control_table import RAD_PER_TICK
from bento_controller.driver.commands import (
    HOLD,
    POSITION,
    POSITION_VELOCITY,
    VELOCITY,
    CommandRejectedError,
    CommandState,
    parse_command,
)
from bento_controller.emulator.servo_model import SimulatedServo
from bento_controller.units import rad_s_per_unit, rad_to_ticks

ARM = load_arm_config(os.path.join(os.path.dirname(__file__), "..", "..", "config", "bento_arm.yaml"))
UNIT = rad_s_per_unit(control_table.get_table("MX-64", 1.0))
PRESENT = [2048, 2200, 2048, 2000, 2300]


def _lead(speed: float) -> int:
    """How far [ticks] a VELOCITY goal leads the present position at ``speed`` [rad/s]."""
    return math.ceil(speed * ARM.bus.velocity_horizon / RAD_PER_TICK) + 1


def _state() -> CommandState:
    state = CommandState(ARM, UNIT, control_table.P1_MAX_MOVING_SPEED, ARM.bus.watchdog_timeout)
    state.hold(PRESENT)
    return state


def test_position_goes_to_clamped_target_at_default_speed() -> None:
    state = _state()
    state.submit(["elbow_flexion", "hand"], [POSITION, POSITION], [0.3, 10.0], [], 0.0, PRESENT)
    targets = state.targets(0.0, PRESENT)
    assert targets[1] == (rad_to_ticks(0.3), round(0.54 / UNIT))
    assert targets[4] == (2800, round(1.07 / UNIT))  # clamped to the hand's max
    assert targets[0] == (2048, round(0.80 / UNIT))  # untouched joints hold


def test_velocity_leads_the_present_position_by_the_horizon_in_its_direction() -> None:
    state = _state()
    state.submit(["wrist_flexion", "wrist_rotation"], [VELOCITY, VELOCITY], [], [0.5, -0.7], 0.0, PRESENT)
    targets = state.targets(0.1, PRESENT)
    assert targets[3] == (2000 + _lead(0.5), round(0.5 / UNIT))
    assert targets[2] == (2048 - _lead(0.7), round(0.7 / UNIT))
    moved = list(PRESENT)
    moved[3] = 2100
    assert state.targets(0.11, moved)[3][0] == 2100 + _lead(0.5)  # refreshed from every cycle's position


def test_velocity_goal_is_clipped_to_the_limit() -> None:
    state = _state()
    near = list(PRESENT)
    near[3] = 3320
    state.submit(["wrist_flexion"], [VELOCITY], [], [0.5], 0.0, near)
    assert state.targets(0.0, near)[3][0] == 3328


def test_velocity_goal_kept_while_the_position_is_unknown() -> None:
    state = _state()
    state.submit(["wrist_flexion"], [VELOCITY], [], [0.5], 0.0, PRESENT)
    unknown = list(PRESENT)
    unknown[3] = None
    assert state.targets(0.01, unknown)[3][0] == 2000 + _lead(0.5)


def test_velocity_respects_direction_flip() -> None:
    bus = dict(ARM.bus.__dict__, reconnect_backoff=list(ARM.bus.reconnect_backoff))
    data = {"bus": bus, "joints": [dict(j.__dict__) for j in ARM.joints]}
    data["joints"][3]["direction"] = -1
    arm = load_arm_config(data)
    state = CommandState(arm, UNIT, 1023, 0.25)
    state.hold(PRESENT)
    state.submit(["wrist_flexion"], [VELOCITY], [], [0.5], 0.0, PRESENT)
    assert state.targets(0.0, PRESENT)[3][0] == 2000 - _lead(0.5)


def test_velocity_capped_and_zero_holds_present() -> None:
    state = _state()
    state.submit(["hand"], [VELOCITY], [], [9.0], 0.0, PRESENT)
    assert state.targets(0.0, PRESENT)[4] == (2300 + _lead(2.0), round(2.0 / UNIT))
    moved = list(PRESENT)
    moved[4] = 2500
    state.submit(["hand"], [VELOCITY], [], [0.0], 0.05, moved)
    assert state.targets(0.06, moved)[4][0] == 2500
    assert state.mode_name(4) == "HOLD"


@pytest.mark.parametrize("speed", [0.01, 0.1, 1.0])
def test_a_stalled_driver_leaves_a_goal_the_servo_stops_at_within_the_horizon(speed: float) -> None:
    """A VELOCITY stream on the shoulder, then no cycle for 13 s: a frozen driver as a lab saw it."""
    state = _state()
    servo = SimulatedServo("MX-64", servo_id=1, protocol=1.0, min_position=1028, max_position=3073,
                           position=2549)
    servo.set_torque(True)
    now, dt = 0.0, 0.005
    while now < 0.5:  # the bus loop at 200 Hz with a fresh command every cycle
        present = [servo.present_position, *PRESENT[1:]]
        state.submit(["shoulder_rotation"], [VELOCITY], [], [speed], now, present)
        servo.set_goal(*state.targets(now, present)[0])
        servo.advance(dt)
        now += dt
    assert servo.position > 2549 + 0.45 * speed / RAD_PER_TICK - 2  # it ran at the commanded speed
    frozen_at = servo.position
    # Stopped within the horizon, plus the two ticks of rounding in the lead at the servo's speed.
    for _ in range(math.ceil((ARM.bus.velocity_horizon + 2 * RAD_PER_TICK / speed) / dt) + 1):
        servo.advance(dt)
    stopped_at = servo.position
    assert stopped_at - frozen_at <= speed * ARM.bus.velocity_horizon / RAD_PER_TICK + 2
    for _ in range(round(13.0 / dt)):
        servo.advance(dt)
    assert servo.position == stopped_at < 3073


def test_position_velocity_clamps_speed_and_never_sends_zero() -> None:
    state = _state()
    state.submit(["shoulder_rotation", "elbow_flexion"], [POSITION_VELOCITY] * 2, [-0.5, 5.0], [0.0, -3.0],
                 0.0, PRESENT)
    targets = state.targets(0.0, PRESENT)
    assert targets[0] == (rad_to_ticks(-0.5), 1)
    assert targets[1] == (2570, round(1.79 / UNIT))
    assert all(t[1] >= 1 for t in targets)


def test_watchdog_expires_velocity_and_holds_where_the_joint_is() -> None:
    state = _state()
    state.submit(["elbow_flexion"], [VELOCITY], [], [0.4], 1.0, PRESENT)
    assert state.targets(1.2, PRESENT)[1][0] == 2200 + _lead(0.4)
    moved = list(PRESENT)
    moved[1] = 2400
    assert state.targets(1.26, moved)[1][0] == 2400
    assert state.watchdog_expiries == 1
    assert state.targets(5.0, moved)[1][0] == 2400  # position holds do not expire
    state.submit(["elbow_flexion"], [POSITION], [0.1], [], 5.0, moved)
    assert state.targets(50.0, moved)[1][0] == rad_to_ticks(0.1)
    assert state.watchdog_expiries == 1


@pytest.mark.parametrize("names, modes, positions, velocities, reason", [
    (["hand"], [POSITION], [float("nan")], [], "non-finite position"),
    (["hand"], [VELOCITY], [], [float("inf")], "non-finite velocity"),
    (["hand", "elbow_flexion"], [POSITION, POSITION], [0.1], [], "1 position entries for 2 names"),
    (["hand"], [POSITION, POSITION], [0.1], [], "2 modes for 1 names"),
    (["tail"], [POSITION], [0.1], [], "unknown joint(s) tail"),
    (["hand"], [7], [0.1], [], "unknown mode(s) [7]"),
    (["hand", "hand"], [POSITION, POSITION], [0.1, 0.2], [], "more than once"),
    ([], [], [], [], "no joints"),
    (["hand"], [POSITION_VELOCITY], [0.1], [], "0 velocity entries for 1 names"),
])
def test_bad_commands_rejected_whole(names, modes, positions, velocities, reason) -> None:
    state = _state()
    before = state.targets(0.0, PRESENT)
    with pytest.raises(CommandRejectedError, match=re.escape(reason)):
        state.submit(names, modes, positions, velocities, 0.0, PRESENT)
    assert state.targets(0.0, PRESENT) == before
    assert state.rejected == 1 and reason in state.last_rejection


def test_nan_in_one_joint_moves_no_joint() -> None:
    state = _state()
    before = state.targets(0.0, PRESENT)
    with pytest.raises(CommandRejectedError):
        state.submit(["elbow_flexion", "hand"], [POSITION, POSITION], [0.2, float("nan")], [], 0.0, PRESENT)
    assert state.targets(0.0, PRESENT) == before


def test_alarm_latch_pins_joint_until_released() -> None:
    state = _state()
    state.submit(["elbow_flexion"], [VELOCITY], [], [0.4], 0.0, PRESENT)
    moved = list(PRESENT)
    moved[1] = 2300
    state.latch(1, moved[1])
    assert state.targets(0.01, moved)[1][0] == 2300
    ignored = state.submit(["elbow_flexion", "hand"], [POSITION, POSITION], [0.0, 0.5], [], 0.02, moved)
    assert ignored == ["elbow_flexion"]
    targets = state.targets(0.03, moved)
    assert targets[1][0] == 2300 and targets[4][0] == rad_to_ticks(0.5)
    state.release(1)
    assert state.targets(0.04, moved)[1][0] == 2300  # still holding after the release
    state.submit(["elbow_flexion"], [POSITION], [0.0], [], 0.05, moved)
    assert state.targets(0.05, moved)[1][0] == 2048


def test_hold_before_first_read_sends_nothing() -> None:
    state = CommandState(ARM, UNIT, 1023, 0.25)
    assert state.targets(0.0, [None] * 5) == [None] * 5
    assert state.targets(0.0, PRESENT)[2] == (2048, round(1.07 / UNIT))
    assert state.goals[0].mode == HOLD


def test_torque_on_speed_hold_is_slow_and_clamped() -> None:
    state = _state()
    outside = list(PRESENT)
    outside[1] = 3000  # past the elbow's max: the torque-on hold creeps to the limit
    state.hold(outside, speed=ARM.bus.torque_on_speed)
    assert state.targets(0.0, outside)[1] == (2570, 5)


def test_reached_uses_tolerance() -> None:
    state = _state()
    state.submit(["hand"], [POSITION], [0.5], [], 0.0, PRESENT)
    goal = rad_to_ticks(0.5)
    assert state.reached(4, goal + 10)  # 10 ticks = 0.015 rad
    assert not state.reached(4, goal + 20)


def test_parse_command_maps_names_to_config_order() -> None:
    requests = parse_command(ARM, ["hand", "shoulder_rotation"], [VELOCITY, VELOCITY], [], [0.1, -0.1])
    assert [r.index for r in requests] == [4, 0]
