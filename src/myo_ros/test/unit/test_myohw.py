"""Decoding the Myo's values: SI units, the quaternion's order, every classifier payload."""

from __future__ import annotations

import math
import struct

import pytest

from myo_ros.client import myohw


def test_imu_is_in_si_with_the_quaternion_as_x_y_z_w():
    # Raw order on the wire is w, x, y, z; a 90 degree turn about z.
    half = round(math.sqrt(0.5) * 16384)
    raw = struct.pack("<10h", half, 0, 0, half, 0, 0, 2048, 16 * 90, 0, -16 * 45)
    sample = myohw.imu(raw)
    x, y, z, w = sample.orientation
    assert (x, y) == (0.0, 0.0)
    assert z == pytest.approx(math.sqrt(0.5)) and w == pytest.approx(math.sqrt(0.5))
    assert math.isclose(x * x + y * y + z * z + w * w, 1.0, rel_tol=1e-12)  # normalised
    assert sample.quaternion_norm == pytest.approx(1.0, abs=1e-4)  # as sent
    impossible = myohw.imu(struct.pack("<10h", 32767, 32767, 32767, 32767, 0, 0, 2048, 0, 0, 0))
    assert impossible.quaternion_norm == pytest.approx(4.0, abs=1e-3)  # kept for the session to refuse
    assert sample.linear_acceleration[2] == pytest.approx(9.80665)
    assert sample.angular_velocity[0] == pytest.approx(math.pi / 2)
    assert sample.angular_velocity[2] == pytest.approx(-math.pi / 4)


def test_imu_refuses_wrong_lengths_and_a_zero_quaternion():
    with pytest.raises(ValueError, match="20 bytes"):
        myohw.imu(bytes(19))
    with pytest.raises(ValueError, match="all zero"):
        myohw.imu(bytes(20))


def test_raw_emg_holds_two_signed_samples():
    first, second = myohw.raw_emg(bytes(range(8)) + bytes([0x80, 0xFF, 0x7F, 0, 1, 2, 3, 4]))
    assert first == (0, 1, 2, 3, 4, 5, 6, 7)
    assert second == (-128, -1, 127, 0, 1, 2, 3, 4)
    with pytest.raises(ValueError):
        myohw.raw_emg(bytes(17))


def test_preprocessed_emg_holds_eight_unsigned_pods_and_the_moving_byte():
    pods, moving = myohw.preprocessed_emg(struct.pack("<8HB", *range(100, 900, 100), 1))
    assert pods == (100, 200, 300, 400, 500, 600, 700, 800) and moving == 1


@pytest.mark.parametrize("payload", [bytes([1, 2, 2]), bytes([1, 2, 2, 0, 0, 0])])
def test_arm_synced_from_three_or_six_bytes(payload):
    event = myohw.classifier(payload)
    assert (event.kind, event.arm, event.xdir) == (myohw.ARM_SYNCED, 2, 2)


def test_an_unknown_arm_is_unknown_not_an_error():
    event = myohw.classifier(bytes([1, 0xFF, 0x7F, 0, 0, 0]))
    assert (event.arm, event.xdir) == (0, 0)


def test_poses_and_an_unknown_pose():
    assert myohw.classifier(bytes([3, 4, 0])).pose == 4
    assert myohw.classifier(bytes([3, 0xFF, 0, 0, 0, 0])).pose == myohw.POSE_UNKNOWN
    assert myohw.classifier(bytes([3, 0x42, 0])).pose == myohw.POSE_UNKNOWN


def test_other_classifier_events_and_bad_lengths():
    assert myohw.classifier(bytes([5, 0, 0, 0, 0, 0])).kind == myohw.LOCKED
    for length in (0, 2, 4, 5, 7):
        with pytest.raises(ValueError, match="3 or 6 bytes"):
            myohw.classifier(bytes(length))


def test_firmware_value_is_exactly_eight_bytes():
    fw = myohw.firmware(struct.pack("<4H", 1, 1, 4, 2))
    assert str(fw) == "1.1.4.2" and not fw.legacy
    assert myohw.firmware(struct.pack("<4H", 0, 9, 0, 1)).legacy
    with pytest.raises(ValueError):
        myohw.firmware(bytes(7))


@pytest.mark.parametrize("mode,byte", [("preprocessed", 1), ("filtered", 2), ("raw", 3), ("none", 0)])
def test_set_mode_for_every_emg_mode(mode, byte):
    assert myohw.set_mode(mode) == bytes([1, 3, byte, 1, 1])


def test_armband_commands():
    assert myohw.never_sleep() == bytes([9, 1, 1])
    assert myohw.vibrate(2) == bytes([3, 1, 2])
    assert myohw.set_leds((1, 2, 3), (4, 5, 6)) == bytes([6, 6, 1, 2, 3, 4, 5, 6])
    assert myohw.legacy_stream_parameters() == struct.pack("<BBBBHBBBBB", 2, 9, 2, 1, 1000, 100, 20, 50, 0, 0)
    with pytest.raises(ValueError):
        myohw.vibrate(4)
    with pytest.raises(ValueError):
        myohw.set_leds((1, 2, 300), (0, 0, 0))


def test_battery_level():
    assert myohw.battery(b"\x57") == 87
    with pytest.raises(ValueError):
        myohw.battery(b"")
