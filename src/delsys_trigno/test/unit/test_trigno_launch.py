"""trigno.launch twice on one roscore: the second launch runs with its own configuration only.

A lab user fixes a typo'd key in a copy of config/trigno.yaml and launches again on the roscore that
is still running. Parameters the first launch loaded must not stay in force: not the typo (the node
would refuse to start again), nor an optional key the new file leaves out.
"""

from __future__ import annotations

import os

import pytest
import yaml

from bento_common.testing.launch_files import needs_package
from bento_common.testing.roscore import private_roscore
from bento_common.waiting import wait_for

pytestmark = pytest.mark.ros

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG_DIR = os.path.join(HERE, "..", "..", "config")
TIMEOUT = 60.0  # [s] roscore, the emulator and the node on a loaded machine
FREE_PORTS = [f"{name}:=0" for name in ("command_port", "emg_port", "acc_port", "im_emg_port", "im_aux_port")]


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


def launch(ros, log: str, *args: str):
    return ros.roslaunch(log, "delsys_trigno", "trigno.launch", "sim:=true", *FREE_PORTS,
                         "ports_param:=/trigno_sim/bound_ports", *args)


@pytest.fixture()
def ros(tmp_path):
    needs_package("delsys_trigno")
    with private_roscore(str(tmp_path), TIMEOUT) as core:
        yield core


def test_a_second_launch_runs_with_its_own_configuration_only(ros, tmp_path) -> None:
    typo = write(tmp_path / "typo.yaml", preset("trigno.yaml", max_slwe=0.001, frame_id="lab_a"))
    sim_a = write(tmp_path / "sim_a.yaml", preset("trigno_sim.yaml", start_delay=0.2))
    first = launch(ros, "first", f"config:={typo}", f"sim_config:={sim_a}")
    wait_for(lambda: "~max_slwe: unknown key" in first.output(), "the typo reported", TIMEOUT, interval=0.2)
    first.wait(TIMEOUT)  # the required node failed: roslaunch ends
    assert ros.has_param("/trigno/max_slwe") and ros.has_param("/trigno_sim/start_delay")

    fixed = write(tmp_path / "fixed.yaml", preset("trigno.yaml", frame_id=None))
    sim_b = write(tmp_path / "sim_b.yaml", preset("trigno_sim.yaml", start_delay=None))
    second = launch(ros, "second", f"config:={fixed}", f"sim_config:={sim_b}")
    try:
        wait_for(lambda: "trigno: streaming" in second.output() or not second.running(),
                 "the node streaming", TIMEOUT, interval=0.2)
        assert "trigno: streaming" in second.output(), second.output()
        for stale in ("/trigno/max_slwe", "/trigno/frame_id", "/trigno_sim/start_delay"):
            assert not ros.has_param(stale), f"{stale} left from the first launch"
        echo = ros.run(["rostopic", "echo", "-n", "1", "/trigno/emg/header/frame_id"])
        # The preset's default, not lab_a.
        assert yaml.safe_load(echo.stdout.split("---")[0]) == "trigno", echo
    finally:
        assert second.stop(TIMEOUT) == 0, second.output()
