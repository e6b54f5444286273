"""The virtual subject performs the thesis's bicep-curl task with the record phase's sensor layout."""

from __future__ import annotations

import math

import numpy as np
import pytest

from acrl_lfd.config import load_config, package_config_path
from acrl_lfd.demonstrations.mapping import DemonstrationMapping, quaternion_roll
from acrl_lfd.subject.joint_servo import SimulatedArm
from acrl_lfd.subject.virtual_subject import VirtualSubject
from bento_controller.config import load_arm_config
from bento_controller.control_table import RAD_PER_TICK
from bento_controller.units import rad_s_per_unit, speed_to_units
from cyberglove.joints import GLOVE_18_JOINT_NAMES


@pytest.fixture(scope="module")
def configs():
    return load_config("subject.yaml", None, {"session": {"duration": 30.0, "seed": 5}}), load_config(
        "lfd.yaml"
    )


@pytest.fixture(scope="module")
def session(configs):
    return VirtualSubject(*configs).synthesize()


def test_elbow_flexion_goes_with_supination_hand_closing_and_wrist_flexion(session):
    truth = session.truth
    elbow = truth["elbow"]
    for k in range(3):  # wrist_rotation (supinated > pronated), wrist_flexion, hand (closed > open)
        assert np.corrcoef(elbow, session.targets[:, k])[0, 1] > 0.8
    flexing = truth["intended_elbow_velocity"] > 0.3
    extending = truth["intended_elbow_velocity"] < -0.3
    # During flexion the distal joints head to the flexed posture, during extension back.
    for k in range(3):
        rate = np.gradient(session.targets[:, k], session.target_times)
        assert np.mean(rate[flexing]) > 0 > np.mean(rate[extending])


def test_elbow_follows_the_intent_through_emg_control(session):
    truth = session.truth
    assert np.abs(truth["elbow"] - truth["intended_elbow"]).mean() < 0.05
    # It moved: the curls span most of the configured amplitude.
    assert np.ptp(session.joint_positions[:, session.joint_names.index("elbow_flexion")]) > 0.5
    # The biceps is active when the elbow flexes, the triceps when it extends.
    emg_t = np.arange(session.emg.shape[0]) / session.emg_rate
    velocity = np.interp(emg_t, truth["time"], truth["intended_elbow_velocity"])
    biceps, triceps = np.abs(session.emg[:, 0]), np.abs(session.emg[:, 2])
    assert biceps[velocity > 0.3].mean() > 3 * biceps[velocity < -0.3].mean()
    assert triceps[velocity < -0.3].mean() > 3 * triceps[velocity > 0.3].mean()


def test_streams_have_the_trigno_glove_and_arm_layouts(session, configs):
    sensors = configs[0]["sensors"]
    assert session.emg.shape[1] == 16 and session.emg.dtype == np.float32
    assert session.emg.shape[0] % sensors["emg_frame_samples"] == 0
    unpaired = [s - 1 for s in range(1, 17) if s not in sensors["electrodes"]]
    assert not session.emg[:, unpaired].any()  # sensors without an electrode read 0
    assert session.aux_channel_names[:4] == ["quat_w", "quat_x", "quat_y", "quat_z"]
    assert session.glove.shape[1] == 18 and tuple(session.glove_names) == GLOVE_18_JOINT_NAMES
    assert abs(np.median(np.diff(session.glove_times)) - 1 / 25.0) < 1e-9
    assert session.joint_positions.shape[1] == 5


def test_targets_are_the_demonstration_mapping_of_glove_and_wrist_roll(session, configs):
    mapping = DemonstrationMapping(configs[1]["demonstration"])
    imu = session.aux_sensor_ids.index(mapping.imu_sensor)
    roll = quaternion_roll(session.aux[:, imu : imu + 4])
    aux_t = np.arange(roll.size) / session.aux_rate
    latest = np.clip(np.searchsorted(aux_t, session.glove_times, side="right") - 1, 0, roll.size - 1)
    expected = mapping.targets(session.glove, roll[latest], session.glove_names)
    np.testing.assert_allclose(session.targets, expected, atol=1e-6)
    # wrist rotation = 2 pi - roll, in the joint frame (0 rad at servo angle pi)
    np.testing.assert_allclose(mapping.wrist_rotation(roll[latest]), np.pi - roll[latest])


def test_same_seed_same_session_and_gain_scales_emg(configs):
    _, lfd = configs
    short = load_config("subject.yaml", None, {"session": {"duration": 8.0, "seed": 9}})
    a = VirtualSubject(short, lfd).synthesize()
    b = VirtualSubject(short, lfd).synthesize()
    np.testing.assert_array_equal(a.emg, b.emg)
    np.testing.assert_array_equal(a.targets, b.targets)
    weak = load_config(
        "subject.yaml", None, {"session": {"duration": 8.0, "seed": 9}, "sensors": {"gain": 0.5}}
    )
    c = VirtualSubject(weak, lfd).synthesize()
    ratio = np.abs(c.emg[:, :4]).mean() / np.abs(a.emg[:, :4]).mean()
    assert 0.4 < ratio < 0.6
    # The re-tuned control moves the elbow the same way on the other day.
    elbow = a.joint_names.index("elbow_flexion")
    assert np.abs(c.joint_positions[:, elbow] - a.joint_positions[:, elbow]).mean() < 0.05


def test_the_subjects_arm_follows_the_drivers_command_semantics():
    """VELOCITY: |v| x the driver's horizon ahead, at |v| (capped); 0 holds, at the default speed."""
    arm_config = load_arm_config(package_config_path("bento_controller", "bento_arm.yaml"))
    elbow = arm_config.joint("elbow_flexion")
    arm = SimulatedArm(arm_config, ["elbow_flexion", "hand"], {"elbow_flexion": 0.0, "hand": 0.5})
    servo = arm.servos["elbow_flexion"]
    unit = rad_s_per_unit(servo.table)

    def lead(speed: float) -> int:
        return math.ceil(speed * arm_config.bus.velocity_horizon / RAD_PER_TICK) + 1

    arm.command({"elbow_flexion": 0.5}, {}, now=0.0)
    before = servo.present_position
    arm.advance(0.0, 0.0135)
    assert servo.goal_position == before + lead(0.5) and servo.goal_speed == round(0.5 / unit)
    assert arm.velocity("elbow_flexion") == pytest.approx(0.5, rel=0.02)
    arm.command({"elbow_flexion": -50.0}, {}, now=0.02)
    before = servo.present_position
    arm.advance(0.02, 0.0135)
    assert servo.goal_position == before - lead(elbow.max_velocity)
    assert servo.goal_speed == speed_to_units(elbow.max_velocity, unit, 1023)
    arm.command({"elbow_flexion": 0.0}, {}, now=0.04)
    arm.advance(0.04, 0.0135)
    assert servo.goal_position == servo.present_position
    assert servo.goal_speed == speed_to_units(elbow.default_speed, unit, 1023)
    hand = arm_config.joint("hand")
    arm.command({}, {"hand": 0.6}, now=0.06)
    arm.advance(0.06, 0.0135)
    assert arm.servos["hand"].goal_speed == speed_to_units(hand.default_speed, unit, 1023)
    # a VELOCITY command older than the driver's watchdog is replaced by a hold
    arm.command({"elbow_flexion": 0.5}, {}, now=1.0)
    arm.advance(1.0 + arm_config.bus.watchdog_timeout + 0.01, 0.0135)
    assert abs(servo.goal_position - servo.present_position) <= 1
    assert servo.goal_speed == speed_to_units(elbow.default_speed, unit, 1023)
