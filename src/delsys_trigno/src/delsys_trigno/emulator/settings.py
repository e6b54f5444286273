"""trigno_sim's settings: the schema of its preset and parameters, and the emulator they describe.

Defaults are those of the shipped preset ``config/trigno_sim.yaml``; a parameter missing from the
node's namespace takes the preset's value. Every problem is reported at once, naming the parameter
(``~sensors[2].mode: 41 is not a sensor mode ...``).
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping

from bento_common.validation import (
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    POSITIVE,
    ConfigError,
    Problem,
    check,
    read_yaml_mapping,
    validate,
)
from delsys_trigno.config import SENSOR_NUMBER, connection_schema, preset_path
from delsys_trigno.emulator.sensors import sensors_from_config
from delsys_trigno.emulator.trigno_sim import TrignoSim
from delsys_trigno.protocol import MODE_NAMES, SENSOR_COUNT, SENSOR_TYPES, STREAMS

PRESET = "trigno_sim.yaml"

_LEVELS = {"type": "object"}  # sensor -> activation: checked by _levels_rule (YAML keys may be integers)


def _one_of(what: str, choices) -> str:
    return "{value!r} is not " + what + " (" + ", ".join(str(c) for c in sorted(choices)) + ")"


SYNTHETIC_SCHEMA: dict = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        "band_hz": {"type": "array", "items": POSITIVE, "minItems": 2, "maxItems": 2},
        "filter_order": {"type": "integer", "minimum": 1, "maximum": 10},
        "rest_rms": NON_NEGATIVE,
        "active_rms": NON_NEGATIVE,
        "activation": _LEVELS,
        "profile": {"type": "array", "items": {
            "type": "object", "additionalProperties": False, "required": ["at", "levels"],
            "properties": {"at": NON_NEGATIVE, "levels": _LEVELS}}},
        "profile_period": NON_NEGATIVE,
        "acc_noise": NON_NEGATIVE,
        "gyro_noise": NON_NEGATIVE,
        "mag_field": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
        "roll": {"type": "object", "additionalProperties": False, "properties": {
            "sensors": {"type": "array", "items": SENSOR_NUMBER},
            "amplitude_deg": {"type": "number"},
            "period": POSITIVE,
            "offset_deg": {"type": "number"}}},
        "seed": NON_NEGATIVE_INT,
    },
}

SCHEMA: dict = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        **connection_schema(listening=True),
        "start_delay": NON_NEGATIVE,
        "stale_timeout": POSITIVE,
        "sensors": {"type": "array", "items": {
            "type": "object", "additionalProperties": False, "required": ["sensor"],
            "properties": {
                "sensor": SENSOR_NUMBER,
                "paired": {"type": "boolean"},
                "type": {"enum": sorted(SENSOR_TYPES), "message": _one_of("a sensor type", SENSOR_TYPES)},
                "mode": {"enum": sorted(MODE_NAMES), "message": _one_of("a sensor mode", MODE_NAMES)},
            }}},
        "signal": {"enum": ["synthetic", "counter", "file"]},
        "signal_file": {"type": "string"},
        "synthetic": SYNTHETIC_SCHEMA,
    },
}


def _sensor_key(key: Any) -> int | None:
    try:
        number = int(key)
    except (TypeError, ValueError):
        return None
    return number if 1 <= number <= SENSOR_COUNT and str(number) == str(key).strip() else None


def _check_levels(levels: Any, path: tuple) -> Iterable[Problem]:
    if not isinstance(levels, Mapping):
        return
    for key, value in levels.items():
        where = (*path, str(key))  # a sensor number as a key, not a list index
        if _sensor_key(key) is None:
            yield Problem(where, f"{key!r} is not a sensor number (1-{SENSOR_COUNT})")
        elif isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
            yield Problem(where, f"an activation is a number in [0, 1], got {value!r}")


def _levels_rule(data: Any) -> Iterable[Problem]:
    synthetic = data.get("synthetic") if isinstance(data, Mapping) else None
    if not isinstance(synthetic, Mapping):
        return
    yield from _check_levels(synthetic.get("activation"), ("synthetic", "activation"))
    profile = synthetic.get("profile")
    for i, step in enumerate(profile if isinstance(profile, list) else []):
        if isinstance(step, Mapping):
            yield from _check_levels(step.get("levels"), ("synthetic", "profile", i, "levels"))


def _band_rule(data: Any) -> Iterable[Problem]:
    synthetic = data.get("synthetic")
    band = synthetic.get("band_hz") if isinstance(synthetic, Mapping) else None
    numbers = isinstance(band, list) and len(band) == 2 and all(isinstance(f, (int, float)) for f in band)
    if numbers and band[0] >= band[1]:
        yield Problem(("synthetic", "band_hz"), f"the low edge must be below the high one, got {band!r}")


def _sensors_rule(data: Any) -> Iterable[Problem]:
    seen: set = set()
    entries = data.get("sensors")
    for i, entry in enumerate(entries if isinstance(entries, list) else []):
        number = entry.get("sensor") if isinstance(entry, Mapping) else None
        if isinstance(number, int) and number in seen:
            yield Problem(("sensors", i, "sensor"), f"sensor {number} is listed twice")
        seen.add(number)


def _signal_file_rule(data: Any) -> Iterable[Problem]:
    if data.get("signal") == "file" and not data.get("signal_file"):
        yield Problem(("signal_file",), "signal: file needs the path of an .npz or .csv")


RULES = (_sensors_rule, _signal_file_rule, _band_rule, _levels_rule)


def read_file(path: str) -> dict:
    """An emulator preset (a file like config/trigno_sim.yaml), checked; ConfigError names the file."""
    data = read_yaml_mapping(path, "trigno_sim preset")
    check(data, SCHEMA, RULES, path, "trigno_sim preset")
    return data


DEFAULTS = read_file(preset_path(PRESET))


def settings_from_params(params: Mapping[str, Any], source: str = "") -> dict:
    """The checked parameters over the preset's defaults; ConfigError lists every problem."""
    values = {**DEFAULTS, **dict(params)}
    found = ["~" + text for text in validate(values, SCHEMA, RULES)]
    if found:
        raise ConfigError(found, source or None, "trigno_sim parameters")
    return values


def sim_from_settings(values: Mapping[str, Any]) -> TrignoSim:
    """The emulator the checked settings describe (not started)."""
    return TrignoSim(
        host=values["host"],
        command_port=values["command_port"],
        ports={name: values[f"{name}_port"] for name in STREAMS},
        sensors=sensors_from_config(values["sensors"]),
        signal=values["signal"],
        signal_config=values["synthetic"],
        signal_path=values["signal_file"],
        start_delay=float(values["start_delay"]),
    )
