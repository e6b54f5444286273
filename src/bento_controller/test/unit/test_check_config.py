"""check_config: offline validation with an exit status a script can test, and the docs' example output."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import yaml

from bento_common.errors import EXIT_BAD_CONFIG
from bento_controller.cli.check_config import main

PACKAGE = os.path.join(os.path.dirname(__file__), "..", "..")
CONFIG_DIR = os.path.join(PACKAGE, "config")
SCRIPT = os.path.join(PACKAGE, "scripts", "check_config")
DOCS = os.path.join(PACKAGE, "..", "..", "docs", "bento_controller.md")
SHIPPED = [os.path.join(CONFIG_DIR, name) for name in
           ("bento_arm.yaml", "mx2_arm.yaml", "wrist_hand_3dof.yaml")]


def three_problems() -> dict:
    """The docs' example: a joint with min > max, an unknown model, and a duplicate of its servo id."""
    with open(os.path.join(CONFIG_DIR, "bento_arm.yaml")) as stream:
        data = yaml.safe_load(stream)
    data["joints"][1]["min"] = 2600
    data["joints"][2]["model"] = "AX-12"
    data["joints"][4]["id"] = 2
    return data


def run(*args: str, cwd: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, cwd=cwd,
                          timeout=60)


def test_shipped_files_pass(capsys) -> None:
    assert main(SHIPPED) == 0
    out = capsys.readouterr().out
    assert out.count(": OK (arm configuration, ") == len(SHIPPED)


def test_the_docs_example_is_what_prints(tmp_path) -> None:
    (tmp_path / "my_arm.yaml").write_text(yaml.safe_dump(three_problems(), sort_keys=False))
    result = run("my_arm.yaml", cwd=str(tmp_path))
    assert result.returncode == EXIT_BAD_CONFIG
    with open(DOCS) as stream:
        docs = stream.read()
    example = re.search(r"check_config my_arm.yaml\n```\n\n```\n(.*?)```", docs, re.S)
    assert example, "the example block of docs/bento_controller.md"
    assert result.stderr == example.group(1)


def test_a_bad_file_among_good_ones_fails_the_run_and_names_the_file(tmp_path) -> None:
    bad = tmp_path / "my_arm.yaml"
    bad.write_text(yaml.safe_dump(three_problems(), sort_keys=False))
    result = run(SHIPPED[0], str(bad))
    assert result.returncode == EXIT_BAD_CONFIG
    assert ": OK (arm configuration, 5 joints" in result.stdout
    assert str(bad) in result.stderr and ": OK" not in result.stderr


def test_unreadable_files_and_other_keys_are_reported(tmp_path) -> None:
    other = tmp_path / "other.yaml"
    other.write_text("channels: []\n")
    result = run(str(other))
    assert result.returncode == EXIT_BAD_CONFIG and "channels: unknown key" in result.stderr
    result = run(str(tmp_path / "absent.yaml"))
    assert result.returncode == EXIT_BAD_CONFIG and "cannot read it" in result.stderr
