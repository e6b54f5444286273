"""The myo_raw node's and myo_sim's parameters: what they may hold, checked all at once.

Parameters come from the preset YAML in config/ and from launch arguments; every wrong one is
reported together, naming it, before anything opens the port.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from bento_common.validation import FRACTION, NON_NEGATIVE, POSITIVE, POSITIVE_INT, Problem, check
from myo_ros.client.myo import Timeouts, parse_address
from myo_ros.client.session import SessionConfig

EMG_MODE_NAMES = ("raw", "filtered", "preprocessed")

_TOPIC = {"type": "string", "minLength": 1}

RAW_NODE_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        "port": {"type": "string"},
        "port_param": {"type": "string"},
        "mac": {"type": "string"},
        "emg_mode": {"enum": list(EMG_MODE_NAMES),
                     "message": "{value!r} is not an EMG mode (raw, filtered or preprocessed)"},
        "emg_topic": _TOPIC, "imu_topic": _TOPIC, "arm_topic": _TOPIC, "gest_topic": _TOPIC,
        "vibrate_topic": _TOPIC,
        "frame_id": {"type": "string"},
        "command_timeout": POSITIVE, "scan_timeout": POSITIVE, "connect_timeout": POSITIVE,
        "attribute_timeout": POSITIVE, "stall_timeout": POSITIVE,
        "backoff_initial": POSITIVE, "backoff_max": POSITIVE,
        "gap_threshold": POSITIVE, "clock_window": POSITIVE,
        "max_slew": NON_NEGATIVE, "catch_up_slew": NON_NEGATIVE,
        "min_rate_fraction": FRACTION,
        "quaternion_tolerance": POSITIVE,
        "low_battery": {"type": "integer", "minimum": 0, "maximum": 100},
        "diagnostics_period": POSITIVE,
        "queue_size": POSITIVE_INT,
    },
}

SIM_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        "signal": {"enum": ["synthetic", "file", "counter"],
                   "message": "{value!r} is not a signal (synthetic, file or counter)"},
        "signal_file": {"type": "string"},
        "address": {"type": "string"},
        "name": {"type": "string", "minLength": 1, "maxLength": 8},
        "firmware": {"type": "array", "items": {"type": "integer", "minimum": 0, "maximum": 65535},
                     "minItems": 4, "maxItems": 4},
        "battery": {"type": "integer", "minimum": 0, "maximum": 100},
        "rssi": {"type": "integer", "minimum": -127, "maximum": 20},
        "classifier_bytes": {"enum": [3, 6],
                             "message": "classifier payloads have 3 or 6 bytes, not {value!r}"},
        "pose_period": POSITIVE, "battery_period": POSITIVE, "sync_delay": POSITIVE,
        "other_devices": {"type": "integer", "minimum": 0, "maximum": 8},
        "stale_timeout": POSITIVE,
    },
}


def _address_rule(key: str):
    def rule(data: Any):
        value = data.get(key) if isinstance(data, dict) else None
        if isinstance(value, str) and value:
            try:
                parse_address(value)
            except ValueError as error:
                yield Problem((key,), str(error))
    return rule


def _backoff_rule(data: Any):
    if not isinstance(data, dict):
        return
    low, high = data.get("backoff_initial"), data.get("backoff_max")
    if isinstance(low, (int, float)) and isinstance(high, (int, float)) and low > high:
        yield Problem(("backoff_initial",), f"backoff_initial {low} is above backoff_max {high}")


@dataclass
class PublishOptions:
    emg_topic: str = "myo_emg"
    imu_topic: str = "myo_imu"
    arm_topic: str = "myo_arm"
    gest_topic: str = "myo_gest"
    vibrate_topic: str = "~vibrate"
    frame_id: str = "myo"
    diagnostics_period: float = 1.0
    queue_size: int = 100
    port_param: str = ""  # take the port from this parameter (myo_sim's ~device)


def raw_node_settings(params: Mapping[str, Any], source: str = "~") -> tuple[SessionConfig, PublishOptions]:
    """A checked SessionConfig and PublishOptions from the node's private parameters."""
    params = dict(params)
    check(params, RAW_NODE_SCHEMA, [_address_rule("mac"), _backoff_rule], source, "myo_raw parameters")
    options = PublishOptions(**{k: params[k] for k in PublishOptions.__dataclass_fields__ if k in params})
    timeouts = Timeouts(**{name: params[f"{name}_timeout"] for name in Timeouts.__dataclass_fields__
                           if f"{name}_timeout" in params})
    session_keys = set(SessionConfig.__dataclass_fields__) - {"timeouts"}
    config = SessionConfig(timeouts=timeouts, **{k: params[k] for k in session_keys if k in params})
    return config, options


def sim_settings(params: Mapping[str, Any], source: str = "~") -> dict:
    """myo_sim's parameters, checked; keys as in SIM_SCHEMA."""
    params = dict(params)
    check(params, SIM_SCHEMA, [_address_rule("address")], source, "myo_sim parameters")
    return params
