from __future__ import annotations

import copy
import os

import pytest
import yaml

from bento_controller.config import ConfigError, load_arm_config, node_arm_config

CONFIG_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "config")


def _bento() -> dict:
    with open(os.path.join(CONFIG_DIR, "bento_arm.yaml")) as stream:
        return yaml.safe_load(stream)


def _problems(data: dict) -> list:
    with pytest.raises(ConfigError) as info:
        load_arm_config(data)
    return info.value.problems


@pytest.mark.parametrize("name", ["bento_arm.yaml", "wrist_hand_3dof.yaml", "mx2_arm.yaml"])
def test_shipped_configurations_load(name: str) -> None:
    arm = load_arm_config(os.path.join(CONFIG_DIR, name))
    assert arm.joints
    for joint in arm.joints:
        assert 0 < joint.max_velocity <= 2.0
        assert 0 <= joint.min < joint.max <= 4095


def test_bento_arm_values() -> None:
    arm = load_arm_config(os.path.join(CONFIG_DIR, "bento_arm.yaml"))
    assert arm.names == ["shoulder_rotation", "elbow_flexion", "wrist_rotation", "wrist_flexion", "hand"]
    assert arm.ids == [1, 2, 3, 4, 5]
    assert [(j.min, j.max) for j in arm.joints] == [(1028, 3073), (1784, 2570), (1028, 3073), (790, 3328),
                                                     (1928, 2800)]
    assert arm.bus.protocol == 1.0 and arm.bus.baud == 1000000 and arm.bus.shutdown == "hold"
    assert arm.joint("elbow_flexion").model == "MX-106"
    assert load_arm_config(os.path.join(CONFIG_DIR, "mx2_arm.yaml")).bus.protocol == 2.0


def test_dict_and_path_forms_agree(tmp_path) -> None:
    path = tmp_path / "arm.yaml"
    path.write_text(yaml.safe_dump(_bento()))
    assert load_arm_config(str(path)) == load_arm_config(_bento())


def test_with_port_changes_only_the_port() -> None:
    arm = load_arm_config(_bento())
    moved = arm.with_port("/dev/ttyUSB7")
    assert moved.bus.port == "/dev/ttyUSB7" and moved.joints == arm.joints
    assert moved.bus.baud == arm.bus.baud


@pytest.mark.parametrize("field, value, expected", [
    ("model", "AX-12",
     "joints[1] (elbow_flexion).model: unknown model 'AX-12' (known: MX-28, MX-64, MX-106)"),
    ("min", -1, "joints[1] (elbow_flexion).min: -1 is outside 0-4095 ticks"),
    ("max", 4096, "joints[1] (elbow_flexion).max: 4096 is outside 0-4095 ticks"),
    ("min", 2570, "joints[1] (elbow_flexion).min: 2570 is not below max 2570"),
    ("max_velocity", 2.5,
     "joints[1] (elbow_flexion).max_velocity: 2.5 must be above 0 and at most 2.0 rad/s"),
    ("default_speed", 1.9, "joints[1] (elbow_flexion).default_speed: 1.9 is above max_velocity 1.79"),
    ("direction", 0, "joints[1] (elbow_flexion).direction: 0 is not 1 or -1"),
    ("tolerance", 0, "joints[1] (elbow_flexion).tolerance: 0 must be a positive number of radians"),
    ("offset", float("nan"), "joints[1] (elbow_flexion).offset: must be a finite number, got nan"),
    ("id", 300, "joints[1] (elbow_flexion).id: 300 is not an integer in 1-252"),
    ("id", True, "joints[1] (elbow_flexion).id: True is not an integer in 1-252"),
])
def test_bad_joint_is_named(field: str, value, expected: str) -> None:
    data = _bento()
    data["joints"][1][field] = value
    assert _problems(data) == [expected]


def test_duplicate_id_and_name() -> None:
    data = _bento()
    data["joints"][4]["id"] = 2
    data["joints"][3]["name"] = "wrist_rotation"
    assert _problems(data) == [
        "joints[3] (wrist_rotation).name: duplicate name 'wrist_rotation' (also joints[2] (wrist_rotation))",
        "joints[4] (hand).id: duplicate id 2 (also joints[1] (elbow_flexion))",
    ]


def test_duplicate_id_is_listed_when_the_other_joint_has_its_own_error() -> None:
    """Three problems, each reported, in the order of the file (the elbow also has id 2)."""
    data = _bento()
    data["joints"][1]["min"] = 2600
    data["joints"][2]["model"] = "AX-12"
    data["joints"][4]["id"] = 2
    assert _problems(data) == [
        "joints[1] (elbow_flexion).min: 2600 is not below max 2570",
        "joints[2] (wrist_rotation).model: unknown model 'AX-12' (known: MX-28, MX-64, MX-106)",
        "joints[4] (hand).id: duplicate id 2 (also joints[1] (elbow_flexion))",
    ]


def test_missing_and_unknown_fields() -> None:
    data = _bento()
    del data["joints"][0]["max"]
    data["joints"][2]["maxvelocity"] = 1.0
    del data["bus"]["port"]
    assert _problems(data) == [
        "bus.port: missing",
        "joints[0] (shoulder_rotation).max: missing",
        "joints[2] (wrist_rotation).maxvelocity: unknown key",
    ]


@pytest.mark.parametrize("field, value, expected", [
    ("protocol", 3.0, "bus.protocol: 3.0 is not 1.0 or 2.0"),
    ("baud", 1234, "bus.baud: 1234 is not one of 9600,"),
    ("shutdown", "drop", "bus.shutdown: 'drop' is not one of 'hold', 'torque_off'"),
    ("return_delay_us", 3, "bus.return_delay_us: 3 must be null or an even number of microseconds in 0-508"),
    ("publish_rate", 500, "bus.publish_rate: 500 is above loop_rate 200"),
    ("watchdog_timeout", 0, "bus.watchdog_timeout: must be above 0, got 0"),
    ("velocity_horizon", 5.0, "bus.velocity_horizon: 5.0 must be 0.02-1 s"),
    ("velocity_horizon", 0.01, "bus.velocity_horizon: 0.01 must be 0.02-1 s"),
    ("temperature_warn", 90, "bus.temperature_warn: 90 is above temperature_error 80"),
    ("reconnect_backoff", [2.0, 0.1], "bus.reconnect_backoff: first 2.0 is above longest 0.1"),
])
def test_bad_bus_values(field: str, value, expected: str) -> None:
    data = _bento()
    data["bus"][field] = value
    problems = _problems(data)
    assert len(problems) == 1 and problems[0].startswith(expected), problems


def test_velocity_horizon_defaults_and_spans_two_bus_cycles() -> None:
    data = _bento()
    del data["bus"]["velocity_horizon"]
    assert load_arm_config(data).bus.velocity_horizon == 0.1
    data["bus"].update(loop_rate=50, publish_rate=50, velocity_horizon=0.03)
    assert _problems(data) == ["bus.velocity_horizon: 0.03 s is shorter than two bus cycles at loop_rate 50: "
                               "the joints would stop between goal refreshes"]


def test_every_problem_reported_at_once() -> None:
    data = _bento()
    for joint in data["joints"]:
        joint["model"] = "XL-320"
    assert len(_problems(data)) == 5


def test_errors_name_the_file(tmp_path) -> None:
    data = _bento()
    data["joints"][1]["min"] = 2600
    path = tmp_path / "arm.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as info:
        load_arm_config(str(path))
    assert str(info.value) == (f"invalid arm configuration {path}:\n"
                               "  joints[1] (elbow_flexion).min: 2600 is not below max 2570")


def test_not_a_mapping_and_unreadable(tmp_path) -> None:
    assert _problems({"bus": copy.deepcopy(_bento()["bus"])}) == ["joints: missing"]
    assert _problems({"bus": copy.deepcopy(_bento()["bus"]), "joints": []}) == [
        "joints: must be a non-empty list of joints"]
    path = tmp_path / "broken.yaml"
    path.write_text("bus: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_arm_config(str(path))
    with pytest.raises(ConfigError, match="cannot read"):
        load_arm_config(str(tmp_path / "absent.yaml"))


def test_protocol_given_as_string() -> None:
    data = _bento()
    data["bus"]["protocol"] = "2.0"
    assert load_arm_config(data).bus.protocol == 2.0


def test_optional_keys_fall_back_to_their_defaults() -> None:
    data = _bento()
    for key in ("diagnostics_rate", "return_delay_us", "torque_on_start", "torque_on_speed",
                "temperature_warn", "temperature_error", "reconnect_backoff"):
        data["bus"].pop(key, None)
    bus = load_arm_config(data).bus
    assert (bus.diagnostics_rate, bus.return_delay_us, bus.comm_timeout) == (1.0, None, None)
    assert (bus.temperature_warn, bus.temperature_error, bus.reconnect_backoff) == (65.0, 80.0, (0.1, 2.0))


def test_the_node_reads_the_whole_file_and_applies_the_launch_overrides(tmp_path) -> None:
    data = _bento()
    data["bus"]["temperature_warn"] = 20
    path = tmp_path / "arm.yaml"
    path.write_text(yaml.safe_dump(data))
    stale = _bento()  # what an earlier launch left on the parameter server: ignored for the file
    stale["bus"]["comm_timeout"] = 0.5
    arm = node_arm_config(str(path), stale, port="/dev/ttyUSB3", shutdown="torque_off")
    assert (arm.bus.temperature_warn, arm.bus.comm_timeout) == (20.0, None)
    assert (arm.bus.port, arm.bus.shutdown) == ("/dev/ttyUSB3", "torque_off")
    assert node_arm_config("", stale).bus.comm_timeout == 0.5
    assert node_arm_config("", stale).bus.port == "/dev/bento_arm"
    assert node_arm_config(str(path), None).bus.loop_rate == 200.0
    assert node_arm_config(str(path), None, loop_rate=100).bus.loop_rate == 100.0  # sim:=true's
    assert node_arm_config(str(path), None, loop_rate="").bus.loop_rate == 200.0


def test_the_node_names_its_parameters_when_they_are_missing_or_wrong() -> None:
    with pytest.raises(ConfigError, match=r"set /bento_controller/config_file \(the arm YAML\)"):
        node_arm_config("", None, namespace="/bento_controller/")
    # The launch overrides are named, and checked by the same schema and rules as the file.
    refused = r"with /bento_controller/shutdown 'drop':\n  bus.shutdown: 'drop' is not one of 'hold', 'torque"
    with pytest.raises(ConfigError, match=refused):
        node_arm_config("", _bento(), shutdown="drop", namespace="/bento_controller/")
    for bad in (20, "fast", float("nan"), -100):  # below publish_rate 50, not a number, ...
        with pytest.raises(ConfigError, match=r"with /bento_controller/loop_rate .*:\n  bus\.(loop|publish)"):
            node_arm_config("", _bento(), loop_rate=bad, namespace="/bento_controller/")
