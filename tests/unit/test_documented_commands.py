"""The commands the docs tell users to type resolve in the workspace environment (tools/env.sh)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = sorted([ROOT / "README.md", *(ROOT / "docs").glob("*.md")])
# `rosrun PKG EXE` at the start of a command line, after an optional `tools/env.sh` or `$ ` prompt
ROSRUN = re.compile(r"^\s*(?:\$ )?(?:tools/env\.sh )?rosrun ([A-Za-z0-9_]+) ([A-Za-z0-9_]+)", re.MULTILINE)
# the ROS command-line tools the docs use (rosrun comes from rosbash, apart from ros-core on Debian)
TOOLS = ("rosrun", "roslaunch", "rostest", "rosbag", "rosnode", "rostopic", "rosparam", "roscore")


def _documented_rosruns():
    return sorted({(m.group(1), m.group(2)) for doc in DOCS for m in ROSRUN.finditer(doc.read_text())})


@pytest.mark.parametrize("tool", TOOLS)
def test_the_ros_tools_the_docs_use_are_on_path(tool):
    assert shutil.which(tool), f"{tool} is not on PATH: tools/setup.sh must install the package with it"


def test_the_docs_name_rosrun_commands():
    assert ("bento_controller", "check_config") in _documented_rosruns()


WORKSPACE_ROSRUNS = [p for p in _documented_rosruns() if (ROOT / "src" / p[0]).is_dir()]


@pytest.mark.parametrize("package,executable", WORKSPACE_ROSRUNS)
def test_each_documented_rosrun_of_a_workspace_package_names_its_executable(package, executable):
    found = [ROOT / "src" / package / room / executable for room in ("nodes", "scripts")]
    assert any(path.is_file() for path in found), f"`rosrun {package} {executable}`: no nodes/ or scripts/"
