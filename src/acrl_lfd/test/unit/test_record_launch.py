"""The record phase's launch files as roslaunch reads them: which nodes, where, with which settings."""

from __future__ import annotations

import os

import pytest

from bento_common.testing.launch_files import load_launch

pytestmark = pytest.mark.ros

LAUNCH = os.path.join(os.path.dirname(__file__), "..", "..", "launch")
RECORD = os.path.join(LAUNCH, "record_demonstration.launch")


def load(*args: str):
    """The roslaunch configuration of the record launch file with ``args``."""
    return load_launch(RECORD, *args).config


def nodes(config) -> dict:
    return {f"{n.namespace}{n.name}": n for n in config.nodes}


def test_the_lab_set_up_runs_the_drivers_and_no_emulator():
    config = load("trigno_host:=192.168.1.20", "glove_host:=10.0.1.7")
    names = set(nodes(config))
    assert {"/bento_controller", "/trigno", "/bento_trigno", "/cyberglove", "/bento_cyberglove",
            "/demonstration_mapping", "/record_demonstration"} <= names
    assert not names & {"/dynamixel_sim", "/trigno_sim", "/glove_sim", "/cyberglove_server", "/live_subject",
                        "/myo_raw"}
    assert config.params["/trigno/host"].value == "192.168.1.20"
    assert config.params["/cyberglove/host"].value == "10.0.1.7"


def test_sim_runs_every_emulator_and_the_subject():
    config = load("sim:=true", "sim_host:=127.0.0.2")
    names = set(nodes(config))
    assert {"/dynamixel_sim", "/trigno_sim", "/glove_sim", "/cyberglove_server", "/live_subject"} <= names
    assert config.params["/glove_sim/source"].value == "held"
    assert "--host 127.0.0.2" in " ".join(nodes(config)["/cyberglove_server"].args.split())
    assert "--wait-for '/live_subject/intent'" in nodes(config)["/record_demonstration"].args


def test_emg_myo_adds_the_myo_and_its_preset():
    config = load("sim:=true", "emg:=myo")
    names = set(nodes(config))
    assert {"/myo_sim", "/myo_raw", "/trigno"} <= names  # the Trigno still measures the training wrist
    assert config.params["/bento_trigno/config_file"].value.endswith("bento_myo.yaml")
    assert config.params["/live_subject/emg"].value == "myo"


def test_a_wrong_emg_stops_the_launch_naming_it():
    with pytest.raises(Exception, match="emg must be trigno or myo, not bogus"):
        load("emg:=bogus")


def test_machine_puts_the_hardware_on_the_other_machine():
    config = load("sim:=true", "machine:=arm-pc", "machine_user:=lab")
    machine = config.machines["bento_hardware"]
    assert machine.address == "arm-pc" and machine.user == "lab"
    assert machine.env_loader.endswith(os.path.join("acrl_lfd", "env_loader.sh"))
    placed = {name: n.machine_name for name, n in nodes(config).items()}
    hardware = ["/bento_controller", "/trigno", "/trigno_sim", "/cyberglove", "/live_subject"]
    hardware.append("/bento_trigno")
    for name in hardware:
        assert placed[name] == "bento_hardware", name
    for name in ("/bento_cyberglove", "/demonstration_mapping", "/record_demonstration"):
        assert placed[name] == "this_machine", name
    assert all(n.machine_name is None for n in load("sim:=true").nodes)
