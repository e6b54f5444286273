"""The live virtual subject and its emulator activations, without ROS."""

from __future__ import annotations

import numpy as np
import pytest

from acrl_lfd.config import load_config, package_config_path
from acrl_lfd.subject.live_emg import EmulatorMuscles, myo_muscles, trigno_muscles
from acrl_lfd.subject.live_subject import LiveSubject
from acrl_lfd.subject.virtual_subject import VirtualSubject
from bento_common.validation import ConfigError
from cyberglove.joints import GLOVE_18_JOINT_NAMES
from delsys_trigno.emulator.sim_signal import DEFAULTS as TRIGNO_SYNTHETIC


@pytest.fixture(scope="module")
def subject():
    config = load_config("subject.yaml", None, {"live": {"horizon": 120.0}})
    return VirtualSubject(config, load_config("lfd.yaml"))


@pytest.fixture(scope="module")
def trigno_control():
    return package_config_path("bento_teleop", "bento_trigno.yaml")


def test_it_rests_until_it_sees_the_elbow(subject, trigno_control):
    live = LiveSubject(subject, trigno_control, seed=1)
    step = live.step(3.0, None)
    assert step.drive == 0.0
    np.testing.assert_array_equal(step.emg_std, live.muscles.rest_std)


def test_the_agonist_works_against_the_elbow_error(subject, trigno_control):
    live = LiveSubject(subject, trigno_control, seed=1)
    positive, negative = live.muscles.positive, live.muscles.negative
    low = live.step(2.0, elbow=-1.0)  # the elbow far below where it should be: flex (biceps)
    assert low.drive == 1.0
    assert (low.emg_std[positive] > 3 * live.muscles.rest_std[positive]).all()
    np.testing.assert_array_equal(low.emg_std[negative], live.muscles.rest_std[negative])
    high = live.step(2.0, elbow=1.5)  # far above: extend (triceps)
    assert high.drive == -1.0
    assert (high.emg_std[negative] > 3 * live.muscles.rest_std[negative]).all()


def test_closed_loop_the_elbow_follows_the_curls(subject, trigno_control):
    """The control gives about drive x scale rad/s (the subject's model of it): the loop tracks the intent."""
    live = LiveSubject(subject, trigno_control, seed=2)
    dt, elbow, errors, angles = 1.0 / live.rate, live.step(0.0, None).intent, [], []
    for k in range(int(30.0 * live.rate)):
        step = live.step(k * dt, elbow)
        elbow += step.drive * live.muscles.scale * dt
        errors.append(abs(elbow - step.intent))
        angles.append(elbow)
    assert np.mean(errors) < 0.05
    assert np.ptp(angles) > 0.5  # it curled


def test_roll_and_glove_give_the_targets_through_the_demonstration_mapping(subject, trigno_control):
    live = LiveSubject(subject, trigno_control, seed=3)
    rows, rolls, targets = [], [], []
    for t in np.arange(0.0, 20.0, 0.1):
        step = live.step(float(t), 0.0)
        assert step.glove.shape == (len(GLOVE_18_JOINT_NAMES),)
        rows.append(step.glove)
        rolls.append(step.roll)
        targets.append(step.targets)
    mapped = subject.mapping.targets(np.array(rows), np.mod(np.array(rolls), 2 * np.pi), GLOVE_18_JOINT_NAMES)
    targets = np.array(targets)
    noise = subject.config["noise"]
    assert np.abs(mapped[:, 0] - targets[:, 0]).max() < 5 * noise["roll"]
    assert np.abs(mapped[:, 1:] - targets[:, 1:]).mean() < 2 * noise["glove"] + 0.01
    assert np.ptp(targets, axis=0).min() > 0.5  # every learned joint is demonstrated


def test_the_seed_decides_the_run(subject, trigno_control):
    def run(seed):
        live = LiveSubject(subject, trigno_control, seed=seed)
        return np.array([live.step(t, 0.1).roll for t in np.arange(0, 10, 0.5)])

    np.testing.assert_array_equal(run(4), run(4))
    assert not np.array_equal(run(4), run(5))


def test_trigno_activation_reproduces_the_wanted_std(subject, trigno_control):
    live = LiveSubject(subject, trigno_control, seed=1)
    muscles = trigno_muscles(live.channels, TRIGNO_SYNTHETIC)
    assert muscles.sensors == [1, 2, 3, 4]
    std = live.step(2.0, elbow=-1.0).emg_std
    levels = np.array(muscles.levels(std))
    rest, active = TRIGNO_SYNTHETIC["rest_rms"], TRIGNO_SYNTHETIC["active_rms"]
    np.testing.assert_allclose(rest + levels * (active - rest), std, rtol=1e-9)


def test_myo_activation_has_every_pod_and_clamps():
    class Channel:
        def __init__(self, sensor):
            self.sensor = sensor

    muscles = myo_muscles([Channel(3), Channel(8)])
    slots = muscles.all_slots(np.array([1e6, 0.0]))
    assert len(slots) == 8 and slots[2] == 1.0 and slots[7] == 0.0 and sum(slots) == 1.0


def test_an_emulator_that_cannot_carry_the_channels_is_refused():
    with pytest.raises(ConfigError, match="sensors \\[9\\]"):
        EmulatorMuscles([3, 9], 4.0, 64.0, slots=8)
    with pytest.raises(ConfigError, match="must exceed its rest"):
        EmulatorMuscles([3], 4.0, 4.0, slots=8)
