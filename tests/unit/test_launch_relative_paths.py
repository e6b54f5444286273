"""Every launch file that takes a file resolves a relative path against the folder roslaunch runs in.

The nodes run in ROS_HOME (~/.ros), so a relative path handed on as typed would name a file there.
Each case launches with a relative name from a user's folder (PWD) and finds the absolute path where
the node reads it: a parameter, or the node's command line.
"""

from __future__ import annotations

import os

import pytest

from bento_common.testing.launch_files import load_launch, needs_package

pytestmark = pytest.mark.ros

SRC = os.path.join(os.path.dirname(__file__), "..", "..", "src")
USER = "/home/lab/session"  # the user's folder: nothing is opened, the launch is only read

# (package, launch file, arguments, where the path arrives: "/param" or "node name args")
CASES = [
    ("bento_controller", "bento_arm.launch", ["sim:=true", "config:=f.yaml"],
     ["/bento_controller/config_file", "/dynamixel_sim/config"]),
    ("bento_teleop", "bento_trigno.launch", ["config:=f.yaml", "save_file:=f.yaml"],
     ["/bento_trigno/config_file", "/bento_trigno/save_file"]),
    ("bento_teleop", "bento_cyberglove.launch", ["config:=f.yaml", "arm_config:=f.yaml"],
     ["/bento_cyberglove/config_file", "/bento_cyberglove/arm_config"]),
    ("bento_teleop", "emg_control.launch", ["config:=f.yaml", "save_file:=f.yaml", "arm:=true",
                                            "arm_config:=f.yaml"],
     ["/bento_trigno/config_file", "/bento_trigno/save_file"]),
    ("cyberglove", "cyberglove.launch", ["sim:=true", "file:=f.csv", "port_file:=f.port",
                                         "calibration:=f.cal"],
     ["/glove_sim/file", "/cyberglove/port_file", "cyberglove_server --calibration",
      "cyberglove_server --port-file"]),
    ("delsys_trigno", "trigno.launch", ["sim:=true", "signal_file:=f.npz"], ["/trigno_sim/signal_file"]),
    ("myo_ros", "myo.launch", ["sim:=true", "signal_file:=f.npz"], ["/myo_sim/signal_file"]),
    ("acrl_lfd", "deploy.launch", ["sim:=true", "policy:=f.npz", "save_to:=f.npz", "config:=f.yaml",
                                   "bag:=f.bag", "arm_config:=f.yaml"],
     ["/acrl_policy/policy", "/acrl_policy/save_to", "/acrl_policy/config", "/bento_controller/config_file",
      "play --bags"]),
    ("acrl_lfd", "deploy_trial.launch", ["policy:=f.npz", "bag:=f.bag", "subject_config:=f.yaml"],
     ["/acrl_policy/policy", "/live_subject/config", "record_trial"]),
    ("acrl_lfd", "gvf.launch", ["sim:=true", "bag:=f.bag", "config:=f.yaml", "load_weights:=f",
                                "save_weights:=f", "vision_config:=f.yaml"],
     ["/gvf/config", "/gvf/load_weights", "/gvf/save_weights", "/vision_features/config", "play"]),
    ("acrl_lfd", "learn.launch", ["bag:=f.bag", "out:=f", "test_bag:=f.bag", "config:=f.yaml"],
     ["train", "train --out", "train --test", "train --config"]),
    ("acrl_lfd", "learn.launch", ["mode:=online", "bag:=f.bag", "policy:=f.npz", "save_to:=f.npz",
                                  "config:=f.yaml", "arm_config:=f.yaml"],
     ["/acrl_policy/policy", "/acrl_policy/save_to", "/acrl_policy/config", "/bento_controller/config_file",
      "play --bags"]),
    ("acrl_lfd", "record_demonstration.launch", ["sim:=true", "bag:=f", "lfd_config:=f.yaml",
                                                 "subject_config:=f.yaml", "arm_config:=f.yaml",
                                                 "emg_config:=f.yaml"],
     ["/demonstration_mapping/config", "/live_subject/config", "/bento_controller/config_file",
      "/bento_trigno/config_file", "record_demonstration"]),
]


def arrived(launch, where: str) -> list:
    """The path-like values at ``where``: a parameter, or the words of a node's command line."""
    if where.startswith("/"):
        return [launch.params[where]]
    name, _, flag = where.partition(" ")
    node = next(n for n in launch.config.nodes if n.name == name or n.type == name)
    words = [w.strip("'") for w in node.args.split()]
    if flag.startswith("--") and "=" not in flag:
        if flag in words:
            return [words[words.index(flag) + 1]]
        return [w.split("=", 1)[1] for w in words if w.startswith(flag + "=")]
    return [w for w in words if w.startswith("f") or w.startswith(USER)][:1]


@pytest.mark.parametrize("package, name, args, places", CASES,
                         ids=[f"{c[1]}:{' '.join(c[2])}" for c in CASES])
def test_a_relative_path_arrives_absolute(monkeypatch, package, name, args, places):
    needs_package(package)
    monkeypatch.setenv("PWD", USER)
    launch = load_launch(os.path.join(SRC, package, "launch", name), *args)
    for where in places:
        values = arrived(launch, where)
        assert values and all(v.startswith(USER + "/f") for v in values), (where, values)


def test_absolute_home_and_empty_paths_are_left_as_they_are(monkeypatch):
    needs_package("acrl_lfd")
    monkeypatch.setenv("PWD", USER)
    launch = load_launch(os.path.join(SRC, "acrl_lfd", "launch", "deploy.launch"), "sim:=true",
                         "policy:=/data/p.npz", "save_to:=~/p.npz", "config:=")
    assert launch.params["/acrl_policy/policy"] == "/data/p.npz"
    assert launch.params["/acrl_policy/save_to"] == "~/p.npz"
    assert launch.params["/acrl_policy/config"] == ""
