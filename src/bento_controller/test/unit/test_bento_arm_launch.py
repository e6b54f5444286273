"""bento_arm.launch: the nodes each argument brings up, and a clean exit of `sim:=true` on Ctrl-C.

roslaunch stops every node at once. The driver must still apply its shutdown behaviour over the
emulated bus and exit without a port error, so this runs the launch file as a user does and reads
what it printed.
"""

from __future__ import annotations

import os
import signal
import subprocess

import pytest
import yaml

from bento_common.launcher import free_port
from bento_common.testing.launch_files import load_launch, needs_package
from bento_common.testing.roscore import private_roscore
from bento_common.waiting import wait_for

pytestmark = pytest.mark.ros

LAUNCH = os.path.join(os.path.dirname(__file__), "..", "..", "launch", "bento_arm.launch")
START_TIMEOUT = 60.0  # [s] roscore, the emulator and the driver on a loaded machine
STOP_TIMEOUT = 60.0


def load(*args: str):
    launch = load_launch(LAUNCH, *args)
    return sorted(n.name for n in launch.config.nodes), launch.params


def test_arguments_pick_the_nodes_and_parameters():
    nodes, params = load()
    assert nodes == ["bento_controller"]
    assert params["/bento_controller/config_file"].endswith("config/bento_arm.yaml")
    assert params["/bento_controller/shutdown"] == ""
    assert params["/bento_controller/port"] == ""
    nodes, params = load("sim:=true", "sim_link:=/dev/null/tty", "shutdown:=torque_off")
    assert nodes == ["bento_controller", "dynamixel_sim"]
    assert params["/bento_controller/port"] == params["/dynamixel_sim/link"] == "/dev/null/tty"
    assert params["/bento_controller/shutdown"] == "torque_off"
    assert params["/dynamixel_sim/config"] == params["/bento_controller/config_file"]


def test_every_node_that_reads_a_yaml_starts_from_a_clean_namespace():
    """clear_params on every node given a YAML: nothing of an earlier launch survives into this one."""
    config = load_launch(LAUNCH, "sim:=true").config
    ours = [n for n in config.nodes if n.package == "bento_controller"]
    assert ours
    cleared = {ns.strip("/") for ns in config.clear_params}
    assert {n.name for n in ours} <= cleared, config.clear_params


def read_text(path: str) -> str:
    with open(path, errors="replace") as log:
        return log.read()


def wait_for_text(path: str, text: str, timeout: float) -> bool:
    return wait_for(lambda: text in read_text(path), f"{text!r} in {path}", timeout, interval=0.2)


def interrupt_once_up(proc: subprocess.Popen, output: str, behaviour: str,
                      signum: int = signal.SIGINT) -> int:
    """Ctrl-C (or ``signum``) to a launch once its driver reports it runs; its exit status (killed if it
    hangs)."""
    try:
        assert wait_for_text(output, f"shutdown behaviour: {behaviour}", START_TIMEOUT), read_text(output)
        proc.send_signal(signum)
        return proc.wait(timeout=STOP_TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


@pytest.mark.parametrize("behaviour, logged", [
    ("hold", "shutdown (hold): holding every joint at its present position"),
    ("torque_off", "shutdown (torque_off): torque off on 5 servos"),
])
def test_sim_launch_stops_cleanly(tmp_path, behaviour: str, logged: str):
    needs_package("bento_controller")
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_HOME=str(tmp_path))
    output = str(tmp_path / "roslaunch.out")
    with open(output, "w") as out:
        proc = subprocess.Popen(
            ["roslaunch", "-p", str(port), "bento_controller", "bento_arm.launch", "sim:=true",
             f"sim_link:={tmp_path / 'ttyBENTO'}", f"shutdown:={behaviour}"],
            stdout=out, stderr=subprocess.STDOUT, env=env)
    assert interrupt_once_up(proc, output, behaviour) == 0
    text = read_text(output)
    assert logged in text, text
    assert "dynamixel_sim: stopping after" in text, text
    problems = [line for line in text.splitlines() if "[ERROR]" in line or "[WARN]" in line]
    assert problems == [], text


def test_a_second_launch_on_the_same_roscore_keeps_nothing_of_the_first(tmp_path):
    """A typo in the first launch's YAML, fixed before the second: the second must start."""
    shipped = os.path.join(os.path.dirname(LAUNCH), "..", "config", "bento_arm.yaml")
    with open(shipped) as stream:
        data = yaml.safe_load(stream)
    good, bad = tmp_path / "good.yaml", tmp_path / "typo.yaml"
    good.write_text(yaml.safe_dump(data))
    data["bus"]["comm_timout"] = 0.01
    bad.write_text(yaml.safe_dump(data))
    with private_roscore(str(tmp_path)) as core:
        env = core.env

        def launch(config, output):
            with open(output, "w") as out:
                return subprocess.Popen(
                    ["roslaunch", "bento_controller", "bento_arm.launch", "sim:=true", f"config:={config}",
                     f"sim_link:={tmp_path / 'ttyBENTO'}"], stdout=out, stderr=subprocess.STDOUT, env=env)

        first = launch(bad, tmp_path / "first.out")
        first.wait(timeout=START_TIMEOUT)  # the required driver refuses the file, roslaunch ends
        text = read_text(str(tmp_path / "first.out"))
        assert "bus.comm_timout: unknown key" in text, text
        assert "exit code 2" in text, text
        second = launch(good, tmp_path / "second.out")
        assert interrupt_once_up(second, str(tmp_path / "second.out"), "hold") == 0
        assert "comm_timout" not in read_text(str(tmp_path / "second.out"))


def test_a_relative_config_is_read_from_the_folder_roslaunch_runs_in(tmp_path):
    """`config:=my_arm.yaml` in the file's folder: the driver (which runs in ROS_HOME) reads that file."""
    needs_package("bento_controller")
    shipped = os.path.join(os.path.dirname(LAUNCH), "..", "config", "bento_arm.yaml")
    with open(shipped) as stream:
        data = yaml.safe_load(stream)
    data["bus"]["shutdown"] = "torque_off"  # only this file says so: the log proves which file was read
    folder = tmp_path / "user"
    folder.mkdir()
    (folder / "my_arm.yaml").write_text(yaml.safe_dump(data))
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_HOME=str(tmp_path), PWD=str(folder))
    output = str(tmp_path / "roslaunch.out")
    with open(output, "w") as out:
        proc = subprocess.Popen(
            ["roslaunch", "-p", str(port), "bento_controller", "bento_arm.launch", "sim:=true",
             "config:=my_arm.yaml", f"sim_link:={tmp_path / 'ttyBENTO'}"],
            stdout=out, stderr=subprocess.STDOUT, env=env, cwd=str(folder))
    assert interrupt_once_up(proc, output, "torque_off") == 0
    assert "cannot read it" not in read_text(output)


def test_a_second_driver_on_the_port_of_a_running_one_exits_naming_it(tmp_path):
    """One driver per port: the second exits with status 3 and names the first, which runs on unharmed."""
    needs_package("bento_controller")
    link = str(tmp_path / "ttyBENTO")
    shipped = os.path.join(os.path.dirname(LAUNCH), "..", "config", "bento_arm.yaml")
    with private_roscore(str(tmp_path)) as core:
        first_out = str(tmp_path / "first.out")
        with open(first_out, "w") as out:
            first = subprocess.Popen(
                ["roslaunch", "bento_controller", "bento_arm.launch", "sim:=true", f"sim_link:={link}"],
                stdout=out, stderr=subprocess.STDOUT, env=core.env)
        try:
            assert wait_for_text(first_out, "shutdown behaviour: hold", START_TIMEOUT), read_text(first_out)
            second = subprocess.run(
                ["rosrun", "bento_controller", "bento_controller", "__name:=second_driver",
                 f"_config_file:={shipped}", f"_port:={link}"],
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=core.env, timeout=START_TIMEOUT)
            text = second.stdout.decode(errors="replace")
            assert second.returncode == 3, text
            assert f"{link} is in use by pid" in text, text
            assert "bento_controller" in text.split("in use by pid", 1)[1], text
            assert first.poll() is None, read_text(first_out)
        finally:
            status = interrupt_once_up(first, first_out, "hold")
    assert status == 0
    text = read_text(first_out)
    assert "shutdown (hold): holding every joint at its present position" in text, text
    problems = [line for line in text.splitlines() if "[ERROR]" in line or "[WARN]" in line]
    assert problems == [], text


@pytest.mark.parametrize("args, status, reason", [
    (["config:={bad}"], 2, "bus.comm_timout: unknown key"),  # a bad configuration
    (["port:={tmp}/ttyNONE", "connect_timeout:=0.5"], 3, "cannot open"),  # no arm on the port
])
def test_bento_launch_exits_with_the_status_of_the_required_driver(tmp_path, args, status, reason):
    shipped = os.path.join(os.path.dirname(LAUNCH), "..", "config", "bento_arm.yaml")
    with open(shipped) as stream:
        data = yaml.safe_load(stream)
    data["bus"]["comm_timout"] = 0.01
    bad = tmp_path / "typo.yaml"
    bad.write_text(yaml.safe_dump(data))
    with private_roscore(str(tmp_path)) as core:
        done = subprocess.run(
            ["rosrun", "bento_common", "bento_launch", "bento_controller", "bento_arm.launch",
             *(a.format(bad=bad, tmp=tmp_path) for a in args)],
            capture_output=True, env=core.env, timeout=START_TIMEOUT)
    out, err = done.stdout.decode(errors="replace"), done.stderr.decode(errors="replace")
    assert done.returncode == status, out + err
    assert reason in out, out
    assert "required node bento_controller-1 (pid " in err and f"with exit code {status}" in err, err


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_bento_launch_stops_a_running_launch_cleanly_with_status_0(tmp_path, signum):
    needs_package("bento_controller")
    output = str(tmp_path / "bento_launch.out")
    with private_roscore(str(tmp_path)) as core, open(output, "w") as out:
        proc = subprocess.Popen(["rosrun", "bento_common", "bento_launch", "bento_controller",
                                 "bento_arm.launch", "sim:=true", f"sim_link:={tmp_path / 'ttyBENTO'}"],
                                stdout=out, stderr=subprocess.STDOUT, env=core.env)
        assert interrupt_once_up(proc, output, "hold", signum) == 0, read_text(output)
    text = read_text(output)
    assert "shutdown (hold): holding every joint at its present position" in text, text
    assert "dynamixel_sim: stopping after" in text, text
