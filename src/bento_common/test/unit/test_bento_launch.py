"""bento_launch's reading of roslaunch's output: the required node that ended a launch, and its status.

The launch itself, through a real roscore, is run in bento_controller's test of bento_arm.launch.
"""

from __future__ import annotations

import io

import pytest

from bento_common.cli.bento_launch import main, run
from bento_common.launcher import RequiredWatcher, exit_status_of

# roslaunch's output as it comes when a required node refuses its configuration (colour codes kept):
# the line with the exit code does not name the node
RULE = "=" * 80
REFUSED = (
    "\x1b[1mprocess[bento_controller-1]: started with pid [4993]\x1b[0m\n"
    "[FATAL] [1798142120.521582]: bento_controller: refusing to start: invalid arm configuration bad.yaml:\n"
    "  bus.comm_timout: unknown key\n"
    f"\x1b[31m{RULE}REQUIRED process [bento_controller-1] has died!\n"
    "process has died [pid 4993, exit code 2, cmd /ws/devel/lib/bento_controller/bento_controller "
    "__name:=bento_controller].\n"
    "log file: /home/u/.ros/log/ef7b/bento_controller-1*.log\n"
    "Initiating shutdown!\n"
    f"{RULE}\x1b[0m\n"
    "[bento_controller-1] killing on exit\n")


def watch(text: str):
    watcher = RequiredWatcher()
    for line in text.splitlines(keepends=True):
        watcher.feed(line)
    return watcher.ended


def test_the_required_node_and_its_exit_code_are_read_across_the_two_lines():
    assert watch(REFUSED) == ("bento_controller-1", 4993, 2)


def test_other_nodes_deaths_and_a_clean_finish():
    other = "[trigno-2] process has died [pid 7, exit code 1, cmd trigno].\nlog file: x\n"
    assert watch(other) is None  # not required: the launch goes on, roslaunch's status counts
    finished = (f"{RULE}REQUIRED process [record-3] has died!\nprocess has finished cleanly\nlog file: x\n"
                "Initiating shutdown!\n")
    assert watch(other + finished) == ("record-3", None, 0)
    assert watch(REFUSED + finished) == ("bento_controller-1", 4993, 2)  # the first one counts


@pytest.mark.parametrize("code, status", [(0, 0), (2, 2), (3, 3), (-9, 137), (-15, 143), (300, 255)])
def test_exit_codes_map_to_shell_statuses(code, status):
    assert exit_status_of(code) == status


def test_without_arguments_it_prints_its_usage(capsys):
    assert main([]) == 2
    assert "usage: bento_launch PACKAGE FILE.launch" in capsys.readouterr().err
    assert main(["--help"]) == 0


@pytest.mark.ros
def test_roslaunch_errors_keep_roslaunch_s_status(tmp_path):
    out, err = io.BytesIO(), io.StringIO()
    assert run([str(tmp_path / "none.launch")], out, err) != 0  # roslaunch's own refusal of the file
    assert b"none.launch" in out.getvalue()
    assert err.getvalue() == ""
