"""trigno.launch twice on one roscore: the second launch runs with its own configuration only.

A lab user fixes a typo'd key in a copy of config/trigno.yaml and launches again on the roscore that
is still running. Parameters the first launch loaded must not stay in force: not the typo (the node
would refuse to start again), nor an optional key the new file leaves out.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess

import pytest
import yaml

from bento_common.waiting import wait_for

rospkg = pytest.importorskip("rospkg")

pytestmark = pytest.mark.ros

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG_DIR = os.path.join(HERE, "..", "..", "config")
TIMEOUT = 60.0  # [s] roscore, the emulator and the node on a loaded machine
FREE_PORTS = [f"{name}:=0" for name in ("command_port", "emg_port", "acc_port", "im_emg_port", "im_aux_port")]


def needs_workspace() -> None:
    try:
        rospkg.RosPack().get_path("delsys_trigno")
    except rospkg.ResourceNotFound:
        pytest.skip("the workspace environment is not sourced (run under tools/env.sh)")


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def preset(name: str, **changes) -> dict:
    with open(os.path.join(CONFIG_DIR, name)) as handle:
        data = yaml.safe_load(handle)
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    return data


def write(path, data: dict) -> str:
    path.write_text(yaml.safe_dump(data))
    return str(path)


def text(path: str) -> str:
    with open(path, errors="replace") as log:
        return log.read()


class Ros:
    """A roscore of its own, and roslaunch / rosparam / rostopic run against it."""

    def __init__(self, tmp_path) -> None:
        self.tmp_path = tmp_path
        self.port = free_port()
        self.env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{self.port}", ROS_HOME=str(tmp_path))
        self.core = self.spawn(["roscore", "-p", str(self.port)], "roscore.out")
        wait_for(lambda: self.run(["rosparam", "list"]).returncode == 0, "the roscore", TIMEOUT, interval=0.2)

    def spawn(self, args: list, log: str) -> subprocess.Popen:
        with open(self.tmp_path / log, "w") as out:
            return subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, env=self.env)

    def run(self, args: list) -> subprocess.CompletedProcess:
        return subprocess.run(args, capture_output=True, text=True, env=self.env, timeout=TIMEOUT)

    def launch(self, log: str, *args: str) -> subprocess.Popen:
        return self.spawn(["roslaunch", "delsys_trigno", "trigno.launch", "sim:=true", *FREE_PORTS,
                           "ports_param:=/trigno_sim/bound_ports", *args], log)

    def has_param(self, name: str) -> bool:
        return self.run(["rosparam", "get", name]).returncode == 0

    def close(self) -> None:
        stop(self.core)


def stop(proc: subprocess.Popen) -> int:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


@pytest.fixture()
def ros(tmp_path):
    needs_workspace()
    core = Ros(tmp_path)
    yield core
    core.close()


def test_a_second_launch_runs_with_its_own_configuration_only(ros, tmp_path) -> None:
    typo = write(tmp_path / "typo.yaml", preset("trigno.yaml", max_slwe=0.001, frame_id="lab_a"))
    sim_a = write(tmp_path / "sim_a.yaml", preset("trigno_sim.yaml", start_delay=0.2))
    first = ros.launch("first.out", f"config:={typo}", f"sim_config:={sim_a}")
    first_log = str(tmp_path / "first.out")
    wait_for(lambda: "~max_slwe: unknown key" in text(first_log), "the typo reported", TIMEOUT, interval=0.2)
    assert first.wait(timeout=TIMEOUT) is not None  # the required node failed: roslaunch ends
    assert ros.has_param("/trigno/max_slwe") and ros.has_param("/trigno_sim/start_delay")

    fixed = write(tmp_path / "fixed.yaml", preset("trigno.yaml", frame_id=None))
    sim_b = write(tmp_path / "sim_b.yaml", preset("trigno_sim.yaml", start_delay=None))
    second = ros.launch("second.out", f"config:={fixed}", f"sim_config:={sim_b}")
    second_log = str(tmp_path / "second.out")
    try:
        wait_for(lambda: "trigno: streaming" in text(second_log) or second.poll() is not None,
                 "the node streaming", TIMEOUT, interval=0.2)
        assert "trigno: streaming" in text(second_log), text(second_log)
        for stale in ("/trigno/max_slwe", "/trigno/frame_id", "/trigno_sim/start_delay"):
            assert not ros.has_param(stale), f"{stale} left from the first launch"
        echo = ros.run(["rostopic", "echo", "-n", "1", "/trigno/emg/header/frame_id"])
        # The preset's default, not lab_a.
        assert yaml.safe_load(echo.stdout.split("---")[0]) == "trigno", echo
    finally:
        assert stop(second) == 0, text(second_log)
