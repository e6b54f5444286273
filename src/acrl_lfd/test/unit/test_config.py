"""lfd.yaml and subject.yaml are checked when loaded: every problem at once, naming the file and the key."""

from __future__ import annotations

import pytest

from acrl_lfd.cli import train as train_cli
from acrl_lfd.config import load_config, package_config_path
from bento_common.validation import ConfigError


def test_every_problem_of_a_user_lfd_file_is_named_with_the_files_and_keys(tmp_path):
    user = tmp_path / "mine.yaml"
    user.write_text(
        "elbow_joint: hand\n"
        "normalization: {elbow_velocity: [2.0, -2.0], joint_angle: [0.5]}\n"
        "plant: {update_period: 0, start: middle}\n"
        "training: {runs: 0, test_action: best}\n"
        "demonstration: {finger_joints: [G_IndexMPJ, G_Elbow], wrist_pitch_sign: 0.5}\n"
    )
    with pytest.raises(ConfigError) as caught:
        load_config("lfd.yaml", str(user))
    error = caught.value
    assert str(user) in str(error) and package_config_path("acrl_lfd", "lfd.yaml") in str(error)
    assert error.problems == [
        "elbow_joint: 'hand' is also a learned joint",
        "demonstration.wrist_pitch_sign: must be 1 or -1, got 0.5",
        "demonstration.finger_joints[1]: 'G_Elbow' is not a glove joint",
        "normalization.elbow_velocity: hi (-2.0) must be greater than lo (2.0)",
        "normalization.joint_angle: must be a [lo, hi] pair or null, got [0.5]",
        "plant.update_period: must be above 0, got 0",
        "plant.start: 'middle' is not one of 'target', 'center'",
        "training.runs: must be at least 1, got 0",
        "training.test_action: 'best' is not one of 'mean', 'sample'",
    ]


def test_unknown_keys_are_refused_naming_the_file(tmp_path):
    user = tmp_path / "typo.yaml"
    user.write_text("plant: {updat_period: 0.04}\ntopicz: {}\n")
    with pytest.raises(ConfigError) as caught:
        load_config("lfd.yaml", str(user))
    assert str(user) in caught.value.source
    assert caught.value.problems == ["plant.updat_period: unknown key", "topicz: unknown key"]


def test_a_subject_file_is_checked_too(tmp_path):
    user = tmp_path / "subject.yaml"
    user.write_text(
        "task: {tempo: -5, period_range: [1.2, 1.5]}\n"
        "glove: {other_joints: {G_Knee: [0, 1]}}\n"
        "sensors: {electrodes: [1, 17], retune_control: 'yes'}\n"
    )
    with pytest.raises(ConfigError) as caught:
        load_config("subject.yaml", str(user))
    assert caught.value.problems == [
        "task.tempo: must be above 0, got -5",
        "task.period_range: must hold 1 and be above 0, got [1.2, 1.5]",
        "glove.other_joints: 'G_Knee' is not a glove joint",
        "sensors.retune_control: must be true or false, got 'yes'",
        "sensors.electrodes[1]: must be at most 16, got 17",
    ]


def test_the_command_line_reports_a_bad_option_as_a_configuration_problem(capsys):
    assert train_cli.main(["missing.bag", "--minutes", "-3", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "command line's options" in err and "training.duration_minutes: must be above 0, got -3.0" in err
