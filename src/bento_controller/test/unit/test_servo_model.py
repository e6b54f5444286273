"""The simulated servo: motion at Moving Speed, limits, signed speed/load, alarms and determinism."""

from __future__ import annotations

import pytest

from bento_controller import control_table as ct
from bento_controller import servo_errors as se
from bento_controller.emulator.servo_memory import ACCESS_DENIED, ACCESS_LIMIT, ACCESS_RANGE, AccessError
from bento_controller.emulator.servo_model import SimulatedServo

TICKS_PER_RPM_S = 4096 / 60.0


def run(servo: SimulatedServo, seconds: float, dt: float = 0.005) -> None:
    for _ in range(round(seconds / dt)):
        servo.advance(dt)


def test_moves_toward_goal_at_moving_speed_and_stops():
    servo = SimulatedServo("MX-28", min_position=1000, max_position=3500, position=2048)
    servo.set_torque(True)
    servo.set_goal(3048, 100)
    run(servo, 0.5)
    expected = 2048 + 100 * 0.114 * TICKS_PER_RPM_S * 0.5
    assert servo.position == pytest.approx(expected, abs=1e-6)
    assert servo.present_speed == 100
    assert servo.moving
    assert servo.get("present_speed") == 100  # CCW: bit 10 clear
    run(servo, 2.0)
    assert servo.present_position == 3048
    assert servo.present_speed == 0 and not servo.moving


def test_moving_speed_zero_means_no_load_speed_and_is_capped():
    for model, speed, rpm in (("MX-28", 0, 55.0), ("MX-106", 1023, 45.0), ("MX-64", 0, 63.0)):
        servo = SimulatedServo(model, position=100)
        servo.set_torque(True)
        servo.set_goal(4000, speed)
        servo.advance(0.1)
        assert servo.position - 100 == pytest.approx(rpm * TICKS_PER_RPM_S * 0.1), model


def test_clockwise_motion_sets_bit_10_and_load_sign():
    servo = SimulatedServo("MX-64", position=3000)
    servo.set_torque(True)
    servo.set_goal(1000, 200)
    run(servo, 0.2)
    raw_speed = servo.get("present_speed")
    assert raw_speed & ct.P1_SIGN_BIT and raw_speed & 0x3FF == 200
    assert ct.decode_p1_signed(raw_speed) == -200
    assert servo.get("present_load") & ct.P1_SIGN_BIT
    assert servo.load < 0


def test_goal_outside_angle_limits_is_clamped_with_the_angle_limit_bit():
    servo = SimulatedServo("MX-28", min_position=1928, max_position=2800, position=2000)
    servo.set_torque(True)
    servo.set_goal(4000, 0)
    assert servo.status_error() & se.ERROR_ANGLE_LIMIT
    run(servo, 1.0)
    assert servo.present_position == 2800
    servo.set_goal(2500)
    assert servo.status_error() == 0


def test_p2_goal_outside_position_limits_is_refused():
    servo = SimulatedServo("MX-28", protocol=2.0, min_position=1000, max_position=3000, position=2000)
    with pytest.raises(AccessError) as err:
        servo.set_goal(3500, 10)
    assert err.value.kind == ACCESS_LIMIT
    assert servo.goal_position == 2000


def test_p2_profile_velocity_units_and_signed_velocity():
    servo = SimulatedServo("MX-106", protocol=2.0, position=3000)
    servo.set_torque(True)
    servo.set_goal(1000, 50)
    servo.advance(0.1)
    assert 3000 - servo.position == pytest.approx(50 * 0.229 * TICKS_PER_RPM_S * 0.1)
    assert servo.get("present_velocity") == -50
    assert servo.table.decode_speed(int.from_bytes(servo.read(128, 4), "little")) == -50


def test_torque_off_does_not_move():
    servo = SimulatedServo("MX-28", position=2048)
    servo.set_goal(3000, 100)
    run(servo, 0.5)
    assert servo.present_position == 2048 and not servo.moving and servo.load == 0.0


def test_p1_alarm_shutdown_zeroes_torque_limit_until_rewritten():
    servo = SimulatedServo("MX-28", position=2048)
    servo.set_torque(True)
    servo.inject_alarm("overload")
    assert servo.status_error() & se.ERROR_OVERLOAD
    assert servo.get("torque_limit") == 0
    servo.set_goal(3000, 100)
    run(servo, 0.2)
    assert servo.present_position == 2048
    servo.clear_alarm("overload")
    assert servo.status_error() == 0
    assert servo.get("torque_limit") == 0  # the shutdown stays until the host restores the limit
    servo.write(34, (1023).to_bytes(2, "little"))
    run(servo, 0.2)
    assert servo.present_position > 2048


def test_p1_alarm_not_in_shutdown_mask_only_reports():
    servo = SimulatedServo("MX-64", position=2048)
    servo.set_torque(True)
    servo.inject_alarm("voltage")  # Shutdown default 36 = overheat + overload
    assert servo.status_error() & se.ERROR_INPUT_VOLTAGE
    assert servo.get("torque_limit") == 1023
    assert servo.get("present_voltage") < servo.get("min_voltage_limit")
    servo.clear_alarm()
    assert servo.get("present_voltage") == 120


def test_injected_overheat_reads_above_the_temperature_limit():
    servo = SimulatedServo("MX-106", position=2048)
    servo.set_torque(True)
    servo.inject_alarm("overheat")
    assert servo.get("present_temperature") > servo.get("temperature_limit")
    assert servo.status_error() & se.ERROR_OVERHEATING and servo.get("torque_limit") == 0


def test_p2_shutdown_latches_until_reboot():
    servo = SimulatedServo("MX-64", protocol=2.0, position=2048)
    servo.set_torque(True)
    servo.inject_alarm("overheat")
    assert servo.get("hardware_error_status") == se.HW_ERROR_OVERHEATING
    assert not servo.torque_enabled
    assert servo.status_error() == se.P2_ERROR_ALERT
    servo.set_torque(True)
    assert not servo.torque_enabled
    servo.clear_alarm()
    assert servo.status_error() == se.P2_ERROR_ALERT
    servo.reboot()
    assert servo.status_error() == 0
    servo.set_torque(True)
    assert servo.torque_enabled


def test_sustained_overload_trips_after_overload_time():
    servo = SimulatedServo("MX-28", position=2048)
    servo.set_torque(True)
    servo.external_load = 1.5
    run(servo, 0.5)
    assert servo.status_error() == 0 and servo.load == pytest.approx(1.0)
    run(servo, 0.6)
    assert servo.status_error() & se.ERROR_OVERLOAD
    assert servo.get("torque_limit") == 0


def test_temperature_rises_under_load():
    servo = SimulatedServo("MX-28", position=2048, ambient_temperature=30.0)
    servo.set_torque(True)
    servo.external_load = 0.5
    run(servo, 60.0, dt=0.5)
    assert 35.0 < servo.temperature < 60.0
    assert servo.get("present_temperature") == round(servo.temperature)


def test_wheel_mode_turns_continuously_and_wraps():
    servo = SimulatedServo("MX-28", position=4000)
    servo.write(6, bytes(4))  # CW = CCW = 0: wheel mode
    servo.set_torque(True)
    servo.write(32, (200).to_bytes(2, "little"))
    servo.advance(0.1)
    assert servo.present_position == round((4000 + 200 * 0.114 * TICKS_PER_RPM_S * 0.1) % 4096)
    assert servo.present_speed == 200


def test_access_errors():
    servo = SimulatedServo("MX-28")
    with pytest.raises(AccessError) as err:
        servo.write(36, b"\x00\x00")
    assert err.value.kind == ACCESS_DENIED
    with pytest.raises(AccessError) as err:
        servo.read(70, 10)
    assert err.value.kind == ACCESS_RANGE
    with pytest.raises(AccessError) as err:
        servo.write(32, (1024).to_bytes(2, "little"))
    assert err.value.kind == ACCESS_RANGE
    p2 = SimulatedServo("MX-28", protocol=2.0)
    p2.set_torque(True)
    with pytest.raises(AccessError) as err:
        p2.write(9, b"\x00")
    assert err.value.kind == ACCESS_DENIED
    with pytest.raises(ValueError):
        SimulatedServo("MX-28", min_position=3000, max_position=100)
    with pytest.raises(ValueError):
        servo.inject_alarm("gremlins")
    with pytest.raises(ValueError):
        servo.advance(float("nan"))
    with pytest.raises(ValueError):
        servo.advance(-0.1)


def test_initial_control_table():
    servo = SimulatedServo("MX-64", servo_id=3, min_position=1028, max_position=3073, return_delay_us=0)
    assert servo.read(0, 2) == (310).to_bytes(2, "little")
    assert servo.id == 3 and servo.get("cw_angle_limit") == 1028 and servo.get("ccw_angle_limit") == 3073
    assert servo.return_delay_s == 0.0
    assert SimulatedServo("MX-64").return_delay_s == pytest.approx(500e-6)
    block = servo.read(*servo.table.state_block)
    state = servo.table.decode_state(block)
    assert state["torque_limit"] == 1023 and state["present_position"] == 2048
    assert state["present_voltage"] == 120 and state["present_temperature"] == 30
    assert servo.goal_position == 2048 and not servo.torque_enabled


def test_advance_is_deterministic():
    def trajectory():
        servo = SimulatedServo("MX-106", protocol=2.0, position=1500)
        servo.set_torque(True)
        out = []
        for step in range(400):
            if step % 50 == 0:
                servo.set_goal(1500 + (step * 7) % 1500, 20 + step % 90)
            servo.external_load = 0.1 * ((step % 13) - 6)
            servo.advance(0.0037)
            out.append(bytes(servo.memory))
        return out

    assert trajectory() == trajectory()
