"""The laptop side's promises: its import chain is the standard library and pyserial; its settings."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from cyberglove.cli.cyberglove_server import settings_from

SRC = os.path.join(os.path.dirname(__file__), "..", "..", "src")


def test_the_server_imports_only_the_standard_library_and_pyserial() -> None:
    code = (
        "import sys; import cyberglove.cli.cyberglove_server; "
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
        "('numpy', 'yaml', 'jsonschema', 'rospy', 'roslib', 'bento_common', 'scipy', 'genpy')); print(bad)"
    )
    env = {"PATH": os.environ.get("PATH", ""), "PYTHONPATH": os.path.abspath(SRC)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def test_settings_merge_file_and_command_line(tmp_path) -> None:
    config = tmp_path / "server.json"
    config.write_text(json.dumps({"rate": 50.0, "port": 6000, "allow": ["10.0.1.0/24"]}))
    settings = settings_from(["--config", str(config), "--glove", "COM3", "--calibration", "a.cal",
                              "--port", "7000", "__name:=cyberglove_server", "__log:=/x.log"])
    assert settings["rate"] == 50.0 and settings["port"] == 7000 and settings["allow"] == ["10.0.1.0/24"]
    assert settings["glove"] == "COM3" and settings["host"] == "0.0.0.0"


@pytest.mark.parametrize("argv, problem", [
    (["--calibration", "a.cal"], "--glove is required"),
    (["--glove", "COM3"], "--calibration is required"),
])
def test_required_settings(argv: list, problem: str) -> None:
    with pytest.raises(SystemExit, match=problem):
        settings_from(argv)


def test_unknown_settings_in_the_file_are_refused(tmp_path) -> None:
    config = tmp_path / "server.json"
    config.write_text(json.dumps({"rat": 50.0}))
    with pytest.raises(SystemExit, match="unknown settings rat"):
        settings_from(["--config", str(config)])
