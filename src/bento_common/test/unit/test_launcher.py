"""Children run in their own session, report their failing lines, and are stopped with their whole group."""

from __future__ import annotations

import os
import signal
import socket
import threading

import pytest

from bento_common.launcher import (
    Child,
    LaunchError,
    PrivateMaster,
    StopRequest,
    free_port,
    on_signals,
    raise_stop_requested,
    restore,
    serve_until_stop_signal,
    tail,
    wait_for_stop_signal,
)
from bento_common.waiting import wait_for


def _gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True


def test_a_free_port_can_be_bound():
    port = free_port()
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", port))


def test_failures_are_read_up_to_the_launchs_own_shutdown(tmp_path):
    output = "\\n".join([
        "[policy-5] process has died [pid 12, exit code 2, cmd policy]",
        "[FATAL] [1.0]: policy: refusing to start: policy.npz is not a usable policy",
        "process has finished cleanly",
        "Initiating shutdown!",
        "[trigno-3] process has died [pid 13, exit code -2, cmd trigno]",
    ])
    child = Child("fake", ["sh", "-c", f"printf '{output}\\n'"], str(tmp_path / "log"), dict(os.environ))
    assert child.wait(10.0) == 0
    assert child.failures() == [
        "[policy-5] process has died [pid 12, exit code 2, cmd policy]",
        "[FATAL] [1.0]: policy: refusing to start: policy.npz is not a usable policy",
    ]
    assert tail(child.log_path, 1) == "[trigno-3] process has died [pid 13, exit code -2, cmd trigno]\n"
    assert tail(str(tmp_path / "missing")) == ""


def test_a_child_that_overstays_is_stopped_with_its_whole_group(tmp_path):
    pid_file = tmp_path / "pid"
    child = Child("slow", ["sh", "-c", f"sleep 30 & echo $! > {pid_file}; wait"], str(tmp_path / "log"),
                  dict(os.environ))
    wait_for(lambda: pid_file.exists() and pid_file.read_text().strip(), "the background sleep", 10.0)
    sleeper = int(pid_file.read_text())
    with pytest.raises(LaunchError, match="slow did not end within 1 s"):
        child.wait(1.0)
    assert not child.running()
    wait_for(lambda: _gone(sleeper), "the group's background sleep to be killed", 10.0)


def test_sigint_and_sigterm_become_a_stop_request_until_restored():
    previous = on_signals(raise_stop_requested)
    try:
        with pytest.raises(StopRequest, match="SIGTERM"):
            os.kill(os.getpid(), signal.SIGTERM)
            wait_for(lambda: False, "the signal", 5.0)
    finally:
        restore(previous)
    assert signal.getsignal(signal.SIGTERM) == previous[signal.SIGTERM]


def test_a_command_line_waits_for_a_stop_signal_and_gives_its_handlers_back():
    before = signal.getsignal(signal.SIGINT)
    timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGTERM))
    timer.start()
    assert wait_for_stop_signal(poll=0.05) == signal.SIGTERM
    assert signal.getsignal(signal.SIGINT) == before


def test_an_emulator_serves_until_a_stop_signal_and_is_stopped_after_its_banner(capsys):
    stopped = []
    timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGTERM))
    timer.start()
    serve_until_stop_signal("sim listening on 1234", lambda: stopped.append(capsys.readouterr().out))
    assert stopped == ["sim listening on 1234\n"]


def test_the_master_environment_points_at_its_own_port_and_log_directory(tmp_path):
    master = PrivateMaster(str(tmp_path / "logs"), env={"ROS_HOME": str(tmp_path)})
    assert master.env["ROS_MASTER_URI"] == f"http://127.0.0.1:{master.port}"
    assert master.env["ROS_LOG_DIR"] == str(tmp_path / "logs") and master.env["ROS_HOME"] == str(tmp_path)
    child = master.spawn("echo", ["sh", "-c", "echo $ROS_MASTER_URI"])
    assert child.wait(10.0) == 0
    assert child.output().strip() == master.uri
    assert child.log_path == str(tmp_path / "logs" / "echo.log")


@pytest.mark.ros
def test_the_private_master_is_on_a_free_port_and_stops(tmp_path):
    pytest.importorskip("rosgraph")
    master = PrivateMaster(str(tmp_path / "logs"))
    try:
        master.start(timeout=60.0)
        assert master.online() and master.port != 11311
    finally:
        master.stop()
    assert not master.online()
