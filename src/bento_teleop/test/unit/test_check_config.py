"""check_config: the teleoperation presets checked offline, with the exit status a script can test."""

from __future__ import annotations

import os
import subprocess
import sys

import yaml

from bento_common.errors import EXIT_BAD_CONFIG
from bento_teleop.cli.check_config import main

PACKAGE = os.path.join(os.path.dirname(__file__), "..", "..")
CONFIG_DIR = os.path.join(PACKAGE, "config")
SCRIPT = os.path.join(PACKAGE, "scripts", "check_config")
ARM = os.path.join(PACKAGE, "..", "bento_controller", "config", "bento_arm.yaml")
TRIGNO, MYO, GLOVE = (os.path.join(CONFIG_DIR, name)
                      for name in ("bento_trigno.yaml", "bento_myo.yaml", "bento_cyberglove.yaml"))


def test_shipped_presets_pass(capsys) -> None:
    assert main(["--arm", ARM, TRIGNO, MYO, GLOVE]) == 0
    out = capsys.readouterr().out
    assert out.count(": OK (") == 3
    assert ("bento_trigno configuration, trigno channels biceps_1, biceps_2, triceps_1, triceps_2 -> "
            "elbow_flexion") in out
    assert "bento_trigno configuration, myo channels biceps, triceps -> elbow_flexion" in out
    assert "bento_cyberglove configuration -> wrist_flexion, hand within the arm's limits" in out


def test_a_glove_preset_without_an_arm_is_checked_on_its_own(capsys) -> None:
    assert main([GLOVE]) == 0
    assert "(joint limits not checked: no --arm)" in capsys.readouterr().out


def test_a_bad_preset_among_good_ones_fails_the_run_and_names_the_file(tmp_path) -> None:
    preset = tmp_path / "trigno.yaml"
    with open(TRIGNO) as stream:
        data = yaml.safe_load(stream)
    data["channels"][3]["sensor"] = 17
    preset.write_text(yaml.safe_dump(data))
    result = subprocess.run([sys.executable, SCRIPT, MYO, str(preset)], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == EXIT_BAD_CONFIG
    assert ": OK (bento_trigno configuration, myo channels" in result.stdout
    assert result.stderr == (
        f"invalid bento_trigno configuration {preset}:\n"
        "  channels[3] (triceps_2).sensor: must be a Trigno sensor number 1-16, got 17\n")


def test_unreadable_presets_and_arms_are_reported(tmp_path, capsys) -> None:
    assert main([str(tmp_path / "absent.yaml")]) == EXIT_BAD_CONFIG
    assert "cannot read it" in capsys.readouterr().err
    assert main(["--arm", str(tmp_path / "absent_arm.yaml"), GLOVE]) == EXIT_BAD_CONFIG
    assert "invalid arm configuration" in capsys.readouterr().err


def test_a_preset_with_the_stale_input_setting_under_its_earlier_name_is_told_the_name_now(tmp_path,
                                                                                          capsys) -> None:
    for shipped in (TRIGNO, GLOVE):
        with open(shipped) as stream:
            data = yaml.safe_load(stream)
        data["watchdog_timeout"] = data.pop("stale_timeout", 0.1)
        preset = tmp_path / os.path.basename(shipped)
        preset.write_text(yaml.safe_dump(data))
        assert main([str(preset)]) == EXIT_BAD_CONFIG
        assert "watchdog_timeout: unknown key: it is called 'stale_timeout' now" in capsys.readouterr().err
