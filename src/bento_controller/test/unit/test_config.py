from __future__ import annotations

import copy
import os

import pytest
import yaml

from bento_controller.config import ConfigError, load_arm_config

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
    ("model", "AX-12", "joint 'elbow_flexion': unknown model 'AX-12'"),
    ("min", -1, "joint 'elbow_flexion': min -1 is outside 0-4095"),
    ("max", 4096, "joint 'elbow_flexion': max 4096 is outside 0-4095"),
    ("min", 2570, "joint 'elbow_flexion': min 2570 is not below max 2570"),
    ("max_velocity", 2.5, "joint 'elbow_flexion': max_velocity 2.5"),
    ("default_speed", 1.9, "joint 'elbow_flexion': default_speed 1.9 is above max_velocity"),
    ("direction", 0, "joint 'elbow_flexion': direction 0"),
    ("tolerance", 0, "joint 'elbow_flexion': tolerance 0"),
    ("offset", float("nan"), "joint 'elbow_flexion': offset nan"),
    ("id", 300, "joint 'elbow_flexion': id 300"),
])
def test_bad_joint_is_named(field: str, value, expected: str) -> None:
    data = _bento()
    data["joints"][1][field] = value
    problems = _problems(data)
    assert len(problems) == 1 and problems[0].startswith(expected), problems


def test_duplicate_id_and_name() -> None:
    data = _bento()
    data["joints"][4]["id"] = 2
    data["joints"][3]["name"] = "wrist_rotation"
    problems = _problems(data)
    assert "joint 'hand': duplicate id 2 (also joint 'elbow_flexion')" in problems
    assert any(p.startswith("joint 'wrist_rotation': duplicate name") for p in problems)


def test_missing_and_unknown_fields() -> None:
    data = _bento()
    del data["joints"][0]["max"]
    data["joints"][2]["maxvelocity"] = 1.0
    del data["bus"]["port"]
    problems = _problems(data)
    assert "joint 'shoulder_rotation': missing field 'max'" in problems
    assert "joint 'wrist_rotation': unknown field 'maxvelocity'" in problems
    assert "bus: missing field 'port'" in problems


@pytest.mark.parametrize("field, value, expected", [
    ("protocol", 3.0, "bus: protocol 3.0"),
    ("baud", 1234, "bus: baud 1234"),
    ("shutdown", "drop", "bus: shutdown 'drop'"),
    ("return_delay_us", 3, "bus: return_delay_us 3"),
    ("publish_rate", 500, "bus: publish_rate 500 is above loop_rate"),
    ("watchdog_timeout", 0, "bus: watchdog_timeout must be a positive"),
])
def test_bad_bus_values(field: str, value, expected: str) -> None:
    data = _bento()
    data["bus"][field] = value
    problems = _problems(data)
    assert len(problems) == 1 and problems[0].startswith(expected), problems


def test_every_problem_reported_at_once() -> None:
    data = _bento()
    for joint in data["joints"]:
        joint["model"] = "XL-320"
    assert len(_problems(data)) == 5


def test_not_a_mapping_and_unreadable(tmp_path) -> None:
    assert _problems({"bus": copy.deepcopy(_bento()["bus"])}) == ["joints: missing, empty or not a list"]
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
