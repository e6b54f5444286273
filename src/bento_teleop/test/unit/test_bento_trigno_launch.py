"""bento_trigno.launch and emg_control.launch resolve, with each argument combination, to the right nodes."""

from __future__ import annotations

import os

import pytest

from bento_common.testing.launch_files import load_launch

LAUNCH = os.path.join(os.path.dirname(__file__), "..", "..", "launch")


def load(name: str, *args: str):
    launch = load_launch(os.path.join(LAUNCH, name), *args)
    return [node.lstrip("/") for node in launch.names], launch.params


def test_bento_trigno_alone_and_with_the_emulated_base_station():
    nodes, params = load("bento_trigno.launch")
    assert nodes == ["bento_trigno"]
    assert params["/bento_trigno/config_file"].endswith("config/bento_trigno.yaml")
    assert params["/bento_trigno/save_file"] == ""
    nodes, params = load("bento_trigno.launch", "sim:=true", "config:=tuned.yaml", "save_file:=out.yaml")
    assert nodes == ["bento_trigno", "trigno", "trigno_sim"]
    folder = os.environ.get("PWD", ".")  # a relative path is the user's, from where roslaunch runs
    assert params["/bento_trigno/config_file"] == folder + "/tuned.yaml"
    assert params["/bento_trigno/save_file"] == folder + "/out.yaml"


def test_emg_control_brings_up_the_chain():
    nodes, _ = load("emg_control.launch", "sim:=true")
    assert nodes == ["bento_controller", "bento_trigno", "dynamixel_sim", "trigno", "trigno_sim"]
    nodes, params = load("emg_control.launch", "arm:=false", "host:=192.168.1.20")
    assert nodes == ["bento_trigno", "trigno"]
    assert params["/trigno/host"] == "192.168.1.20"


def test_myo_control_brings_up_the_chain_on_a_myo():
    nodes, params = load("myo_control.launch", "sim:=true")
    assert nodes == ["bento_controller", "bento_trigno", "dynamixel_sim", "myo_raw", "myo_sim"]
    assert params["/bento_trigno/config_file"].endswith("config/bento_myo.yaml")
    nodes, params = load("myo_control.launch", "arm:=false", "port:=/dev/ttyACM0")
    assert nodes == ["bento_trigno", "myo_raw"]
    assert params["/myo_raw/port"] == "/dev/ttyACM0"


@pytest.mark.parametrize("name", ["bento_trigno.launch", "emg_control.launch", "myo_control.launch",
                                  "bento_cyberglove.launch"])
def test_every_teleop_node_that_reads_a_yaml_starts_from_a_clean_namespace(name: str):
    """clear_params on every mapping node given a YAML: nothing of an earlier launch survives."""
    config = load_launch(os.path.join(LAUNCH, name), "sim:=true").config
    ours = [n for n in config.nodes if n.package == "bento_teleop"]
    assert ours
    cleared = {ns.strip("/") for ns in config.clear_params}
    assert {n.name for n in ours} <= cleared, config.clear_params
