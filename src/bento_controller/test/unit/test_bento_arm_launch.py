"""bento_arm.launch: the nodes each argument brings up, and a clean exit of `sim:=true` on Ctrl-C.

roslaunch stops every node at once. The driver must still apply its shutdown behaviour over the
emulated bus and exit without a port error, so this runs the launch file as a user does and reads
what it printed.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time

import pytest

roslaunch = pytest.importorskip("roslaunch.config")
xmlloader = pytest.importorskip("roslaunch.xmlloader")
rospkg = pytest.importorskip("rospkg")

pytestmark = pytest.mark.ros

LAUNCH = os.path.join(os.path.dirname(__file__), "..", "..", "launch", "bento_arm.launch")
START_TIMEOUT = 60.0  # [s] roscore, the emulator and the driver on a loaded machine
STOP_TIMEOUT = 60.0


def needs_workspace() -> None:
    try:
        rospkg.RosPack().get_path("bento_controller")
    except rospkg.ResourceNotFound:
        pytest.skip("the workspace environment is not sourced (run under tools/env.sh)")


def load(*args: str):
    needs_workspace()
    config = roslaunch.ROSLaunchConfig()
    xmlloader.XmlLoader().load(LAUNCH, config, argv=["roslaunch", *args], verbose=False)
    return sorted(n.name for n in config.nodes), {k: p.value for k, p in config.params.items()}


def test_arguments_pick_the_nodes_and_parameters():
    nodes, params = load()
    assert nodes == ["bento_controller"]
    assert params["/bento_controller/bus/shutdown"] == "hold"
    assert params["/bento_controller/port"] == ""
    nodes, params = load("sim:=true", "sim_link:=/dev/null/tty", "shutdown:=torque_off")
    assert nodes == ["bento_controller", "dynamixel_sim"]
    assert params["/bento_controller/port"] == params["/dynamixel_sim/link"] == "/dev/null/tty"
    assert params["/bento_controller/bus/shutdown"] == "torque_off"


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def read_text(path: str) -> str:
    with open(path, errors="replace") as log:
        return log.read()


def wait_for_text(path: str, text: str, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if text in read_text(path):
            return True
        time.sleep(0.2)
    return False


@pytest.mark.parametrize("behaviour, logged", [
    ("hold", "shutdown (hold): holding every joint at its present position"),
    ("torque_off", "shutdown (torque_off): torque off on 5 servos"),
])
def test_sim_launch_stops_cleanly(tmp_path, behaviour: str, logged: str):
    needs_workspace()
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_HOME=str(tmp_path))
    output = str(tmp_path / "roslaunch.out")
    with open(output, "w") as out:
        proc = subprocess.Popen(
            ["roslaunch", "-p", str(port), "bento_controller", "bento_arm.launch", "sim:=true",
             f"sim_link:={tmp_path / 'ttyBENTO'}", f"shutdown:={behaviour}"],
            stdout=out, stderr=subprocess.STDOUT, env=env)
    try:
        assert wait_for_text(output, f"shutdown behaviour: {behaviour}", START_TIMEOUT), read_text(output)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=STOP_TIMEOUT) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    text = read_text(output)
    assert logged in text, text
    assert "dynamixel_sim: stopping after" in text, text
    problems = [line for line in text.splitlines() if "[ERROR]" in line or "[WARN]" in line]
    assert problems == [], text
