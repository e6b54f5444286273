"""The shared validation: schema findings and rules together, worded the same on every jsonschema."""

from __future__ import annotations

import pytest

from bento_common.validation import (
    POSITIVE,
    ConfigError,
    Problem,
    check,
    read_yaml_mapping,
    section,
    validate,
)

SCHEMA = {
    "type": "object",
    "required": ["bus", "joints"],
    "additionalProperties": False,
    "properties": {
        "bus": {
            "type": "object",
            "required": ["rate"],
            "additionalProperties": False,
            "properties": {"rate": {"type": "number", "exclusiveMinimum": 0},
                           "mode": {"enum": ["hold", "torque_off"]}},
        },
        "joints": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["name", "id"],
                "properties": {
                    "name": {"type": "string", "minLength": 1},
                    "id": {"type": "integer", "minimum": 1, "maximum": 252,
                           "message": "id {value!r} is not an integer in 1-252"},
                    "min": {"type": "integer"},
                    "max": {"type": "integer"},
                },
            },
        },
    },
}


def duplicate_ids(data):
    seen = {}
    for index, joint in enumerate(data.get("joints") or []):
        if isinstance(joint, dict) and isinstance(joint.get("id"), int):
            if joint["id"] in seen:
                also = seen[joint["id"]]
                yield Problem(("joints", index, "id"), f"duplicate id {joint['id']} (also joints[{also}])")
            else:
                seen[joint["id"]] = index


def min_below_max(data):
    for index, joint in enumerate(data.get("joints") or []):
        bounds = [joint.get(k) for k in ("min", "max")] if isinstance(joint, dict) else []
        if all(isinstance(b, int) for b in bounds) and bounds and bounds[0] >= bounds[1]:
            yield Problem(("joints", index, "min"), f"min {joint['min']} is not below max {joint['max']}")


def test_a_valid_configuration_has_no_problems():
    data = {"bus": {"rate": 100.0, "mode": "hold"}, "joints": [{"name": "a", "id": 1}]}
    assert validate(data, SCHEMA, [duplicate_ids]) == []
    check(data, SCHEMA, [duplicate_ids], source="arm.yaml")


def test_every_problem_is_listed_in_the_order_of_the_file():
    data = {
        "joints": [
            {"name": "a", "id": 3, "min": 10, "max": 5},
            {"name": "b", "id": 3, "colour": "red"},
            {"name": "c", "id": 999},
        ],
        "bus": {"rate": -1, "mode": "sleep", "extra": 1},
    }
    problems = validate(data, SCHEMA, [duplicate_ids, min_below_max])
    assert problems == [
        "joints[0] (a).min: min 10 is not below max 5",
        "joints[1] (b).id: duplicate id 3 (also joints[0])",
        "joints[2] (c).id: id 999 is not an integer in 1-252",
        "bus.rate: must be above 0, got -1",
        "bus.mode: 'sleep' is not one of 'hold', 'torque_off'",
        "bus.extra: unknown key",
    ]


def test_missing_keys_types_and_non_finite_numbers_are_named():
    data = {"bus": {"rate": float("nan")}, "joints": [{"name": "", "id": True}, {"id": 2}]}
    problems = validate(data, SCHEMA)
    assert "bus.rate: must be a finite number, got nan" in problems
    assert "joints[0].name: must not be empty" in problems
    assert "joints[0].id: id True is not an integer in 1-252" in problems
    assert "joints[1].name: missing" in problems


def test_the_error_names_the_source_and_keeps_every_problem():
    with pytest.raises(ConfigError) as caught:
        check({"bus": {}}, SCHEMA, source="arm.yaml", what="arm configuration")
    assert caught.value.problems == ["bus.rate: missing", "joints: missing"]
    assert str(caught.value).startswith("invalid arm configuration arm.yaml:\n  bus.rate: missing")


def test_unreadable_and_malformed_files_name_the_file(tmp_path):
    with pytest.raises(ConfigError, match=r"absent\.yaml") as caught:
        read_yaml_mapping(str(tmp_path / "absent.yaml"))
    assert "cannot read it" in caught.value.problems[0]
    bad = tmp_path / "bad.yaml"
    bad.write_text("bus: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        read_yaml_mapping(str(bad))
    scalar = tmp_path / "scalar.yaml"
    scalar.write_text("42\n")
    with pytest.raises(ConfigError, match="must be a mapping, got int"):
        read_yaml_mapping(str(scalar))


def test_a_renamed_key_is_refused_with_its_name_now() -> None:
    schema = section({"stale_timeout": POSITIVE, "other": POSITIVE}, optional=("stale_timeout",),
                     renamed={"watchdog_timeout": "stale_timeout"})
    assert validate({"other": 1, "watchdog_timeout": 0.1, "extra": 2}, schema) == [
        "watchdog_timeout: unknown key: it is called 'stale_timeout' now",
        "extra: unknown key",
    ]
    assert validate({"other": 1, "stale_timeout": 0.1}, schema) == []
