"""myo.launch and multiple_myo.launch resolve, with each argument combination, to the right nodes."""

from __future__ import annotations

import os

from bento_common.testing.launch_files import load_launch

LAUNCH = os.path.join(os.path.dirname(__file__), "..", "..", "launch")


def load(name: str, *args: str):
    launch = load_launch(os.path.join(LAUNCH, name), *args)
    return launch.names, launch.params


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
