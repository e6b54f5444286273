"""myo.launch and multiple_myo.launch resolve, with each argument combination, to the right nodes."""

from __future__ import annotations

import os

import pytest

roslaunch = pytest.importorskip("roslaunch.config")
xmlloader = pytest.importorskip("roslaunch.xmlloader")
rospkg = pytest.importorskip("rospkg")

LAUNCH = os.path.join(os.path.dirname(__file__), "..", "..", "launch")


def load(name: str, *args: str):
    try:
        rospkg.RosPack().get_path("myo_ros")
    except rospkg.ResourceNotFound:
        pytest.skip("the workspace environment is not sourced (run under tools/env.sh)")
    config = roslaunch.ROSLaunchConfig()
    xmlloader.XmlLoader().load(os.path.join(LAUNCH, name), config, argv=["roslaunch", *args], verbose=False)
    nodes = sorted(f"{n.namespace}{n.name}" for n in config.nodes)
    return nodes, {k: p.value for k, p in config.params.items()}


def test_myo_launch_on_a_dongle_and_in_simulation():
    nodes, params = load("myo.launch", "port:=/dev/ttyACM3", "mac:=FA:3A:9A:16:C4:12", "emg_mode:=filtered")
    assert nodes == ["/myo_raw"]
    assert params["/myo_raw/port"] == "/dev/ttyACM3" and params["/myo_raw/emg_mode"] == "filtered"
    assert params["/myo_raw/mac"] == "FA:3A:9A:16:C4:12" and "/myo_raw/port_param" not in params
    assert params["/myo_raw/emg_topic"] == "myo_emg" and params["/myo_raw/command_timeout"] == 1.0
    nodes, params = load("myo.launch", "sim:=true", "signal:=counter")
    assert nodes == ["/myo_raw", "/myo_sim"]
    assert params["/myo_raw/port_param"] == "myo_sim/device" and params["/myo_sim/signal"] == "counter"


def test_multiple_myo_gives_each_armband_its_namespace_and_dongle():
    nodes, params = load("multiple_myo.launch", "first_port:=/dev/ttyACM0", "second_port:=/dev/ttyACM1",
                         "second_ns:=myo_b")
    assert nodes == ["/myo_b/myo_raw", "/myo_left/myo_raw"]
    assert params["/myo_left/myo_raw/port"] == "/dev/ttyACM0"
    assert params["/myo_b/myo_raw/port"] == "/dev/ttyACM1"
    nodes, params = load("multiple_myo.launch", "sim:=true")
    assert nodes == ["/myo_left/myo_raw", "/myo_left/myo_sim", "/myo_right/myo_raw", "/myo_right/myo_sim"]
    assert params["/myo_left/myo_sim/address"] != params["/myo_right/myo_sim/address"]
