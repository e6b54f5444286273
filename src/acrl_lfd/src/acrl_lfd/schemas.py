"""What lfd.yaml, subject.yaml and learning.yaml must hold: a JSON Schema each, plus cross-field rules.

They are checked by ``bento_common.validation`` (the stack's one way to validate configuration) when
:func:`acrl_lfd.config.load_config` or :func:`acrl_lfd.learning.presets.load_preset` reads them, so the
pipeline's code can rely on the types and ranges below. The key reference is docs/acrl_lfd.md and
docs/learning.md.
"""

from __future__ import annotations

from typing import Any, Iterator

from acrl_lfd.learning import acrl, td
from bento_common.validation import (
    FLAG,
    FRACTION,
    NAME,
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    NUMBER,
    POSITIVE,
    POSITIVE_INT,
    RANGE,
    TOPIC,
    YAML_FILE,
    Problem,
    section,
)
from cyberglove.joints import GLOVE_18_JOINT_NAMES

LEARNED_JOINTS = ("wrist_rotation", "wrist_flexion", "hand")

GLOVE_JOINT = {"enum": list(GLOVE_18_JOINT_NAMES), "message": "{value!r} is not a glove joint"}


# -- lfd.yaml -----------------------------------------------------------------------------------------------

LFD_SCHEMA = section({
    "learned_joints": {"type": "array", "items": {"enum": list(LEARNED_JOINTS)}, "minItems": 1,
                       "uniqueItems": True},
    "elbow_joint": NAME,
    "arm_config": YAML_FILE,
    "proportional_control": YAML_FILE,
    "topics": section({k: TOPIC for k in ("emg", "imu", "glove", "joint_states", "targets")}),
    "demonstration": section({
        "servo_center_angle": NUMBER,
        "imu_sensor": {"type": "integer", "minimum": 1, "maximum": 16},
        "wrist_pitch_joint": GLOVE_JOINT,
        "wrist_pitch_sign": {"enum": [1, -1, 1.0, -1.0], "message": "must be 1 or -1, got {value!r}"},
        "finger_joints": {"type": "array", "items": GLOVE_JOINT, "minItems": 1, "uniqueItems": True},
        "finger_flexion_open": NUMBER,
        "finger_flexion_closed": NUMBER,
        "hand_open": NUMBER,
        "hand_closed": NUMBER,
    }),
    "normalization": section({
        "emg_differential": RANGE,
        "elbow_angle": {"anyOf": [RANGE, {"type": "null"}],
                        "message": "must be a [lo, hi] pair or null, got {value!r}"},
        "elbow_velocity": RANGE,
        "joint_angle": {"anyOf": [RANGE, {"type": "null"}],
                        "message": "must be a [lo, hi] pair or null, got {value!r}"},
    }),
    "plant": section({
        "update_period": POSITIVE,
        "action_period": POSITIVE,
        "velocity_bound": POSITIVE,
        "servo_lag": NON_NEGATIVE,
        "start": {"enum": ["target", "center"]},
        "policy_sigma_max": POSITIVE,
        "limit_guard": section({
            "enabled": FLAG,
            "margin": POSITIVE,
            "dwell": POSITIVE,
            "retreat_speed": POSITIVE,
            "retreat_distance": POSITIVE,
            "long_at_limit": FRACTION,
        }),
    }, optional=("limit_guard", "policy_sigma_max")),  # policy files written before them have neither
    "alignment": section({
        "max_gap": POSITIVE,
        "elbow_velocity": {"enum": ["joint_states", "differentiate"]},
        "min_duration": NON_NEGATIVE,
    }, optional=("min_duration",)),  # policy files written before it carry configurations without it
    "training": section({
        "preset": NAME,
        "duration_minutes": POSITIVE,
        "runs": POSITIVE_INT,
        "seed": NON_NEGATIVE_INT,
        "window_minutes": POSITIVE,
        "test_checkpoints": NON_NEGATIVE_INT,
        "test_action": {"enum": ["mean", "sample"]},
        "trajectory_seconds": POSITIVE,
    }),
})


def list_entries(data: Any, key: str) -> Iterator[tuple[int, dict]]:
    """(index, entry) of the mappings in ``data[key]``, a list: what a cross-field rule may read of a file
    the schema has not accepted yet (anything else there is the schema's to report)."""
    entries = data.get(key) if isinstance(data, dict) else None
    for index, entry in enumerate(entries if isinstance(entries, list) else []):
        if isinstance(entry, dict):
            yield index, entry


def _ranges_increase(data: Any) -> Iterator[Problem]:
    norm = data.get("normalization") if isinstance(data, dict) else None
    for key, value in (norm.items() if isinstance(norm, dict) else ()):
        if (isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value)
                and not value[1] > value[0]):
            yield Problem(("normalization", key), f"hi ({value[1]!r}) must be greater than lo ({value[0]!r})")


def _elbow_is_not_learned(data: Any) -> Iterator[Problem]:
    learned = data.get("learned_joints") if isinstance(data, dict) else None
    elbow = data.get("elbow_joint") if isinstance(data, dict) else None
    if isinstance(learned, list) and isinstance(elbow, str) and elbow in learned:
        yield Problem(("elbow_joint",), f"{data['elbow_joint']!r} is also a learned joint")


def _hand_opens_and_closes(data: Any) -> Iterator[Problem]:
    demo = data.get("demonstration") if isinstance(data, dict) else None
    if isinstance(demo, dict) and demo.get("finger_flexion_open") == demo.get("finger_flexion_closed"):
        yield Problem(("demonstration", "finger_flexion_closed"), "must differ from finger_flexion_open")


LFD_RULES = (_ranges_increase, _elbow_is_not_learned, _hand_opens_and_closes)

# -- subject.yaml -------------------------------------------------------------------------------------------

_POSTURE = section({"extended": NUMBER, "flexed": NUMBER, "delay": NON_NEGATIVE, "duration": POSITIVE})

SUBJECT_SCHEMA = section({
    "session": section({
        "duration": POSITIVE,
        "seed": NON_NEGATIVE_INT,
        "start_time": NON_NEGATIVE,
        "lead_in": NON_NEGATIVE,
    }),
    "task": section({
        "tempo": POSITIVE,
        "flexion": POSITIVE,
        "top_hold": POSITIVE,
        "extension": POSITIVE,
        "bottom_hold": POSITIVE,
        "elbow_extended": NUMBER,
        "amplitude": POSITIVE,
        "variability": NON_NEGATIVE,
        "period_range": RANGE,
        "amplitude_range": RANGE,
        "posture_variation": NON_NEGATIVE,
        "postures": section({joint: _POSTURE for joint in LEARNED_JOINTS}),
    }),
    "glove": section({
        "mpj_share": POSITIVE,
        "pij_share": POSITIVE,
        "other_joints": {
            "type": "object",
            "propertyNames": GLOVE_JOINT,
            "additionalProperties": RANGE,
        },
    }),
    "subject_control": section({
        "feedback_gain": NON_NEGATIVE,
        "rest_tone": NON_NEGATIVE,
        "deadband": NON_NEGATIVE,
    }),
    "live": section({"rate": POSITIVE, "horizon": POSITIVE}),
    "noise": section({k: NON_NEGATIVE for k in ("glove", "roll", "pitch_yaw", "emg_baseline")}),
    "sensors": section({
        "gain": POSITIVE,
        "retune_control": FLAG,
        "emg_rate": POSITIVE,
        "emg_frame_samples": POSITIVE_INT,
        "emg_sensors": {"type": "integer", "minimum": 1, "maximum": 16},
        "emg_lsb": POSITIVE,
        "electrodes": {"type": "array", "items": {"type": "integer", "minimum": 1, "maximum": 16},
                       "minItems": 1, "uniqueItems": True},
        "upper_arm_roll": NUMBER,
        "aux_rate": POSITIVE,
        "aux_frame_samples": POSITIVE_INT,
        "glove_rate": POSITIVE,
        "glove_resolution": POSITIVE,
        "joint_state_rate": POSITIVE,
        "joint_velocity_resolution": POSITIVE,
    }),
})


def _subject_ranges_increase(data: Any) -> Iterator[Problem]:
    task = data.get("task") if isinstance(data, dict) else None
    for key in ("period_range", "amplitude_range"):
        value = task.get(key) if isinstance(task, dict) else None
        if (isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value)
                and not 0 < value[0] <= 1 <= value[1]):
            yield Problem(("task", key), f"must hold 1 and be above 0, got {value!r}")


def _electrodes_exist(data: Any) -> Iterator[Problem]:
    sensors = data.get("sensors") if isinstance(data, dict) else None
    if not isinstance(sensors, dict) or not isinstance(sensors.get("emg_sensors"), int):
        return
    for index, sensor in enumerate(sensors.get("electrodes") or []):
        if isinstance(sensor, int) and sensors["emg_sensors"] < sensor <= 16:  # above 16: the schema says
            yield Problem(("sensors", "electrodes", index),
                          f"sensor {sensor} is not among the {sensors['emg_sensors']} emg_sensors")


SUBJECT_RULES = (_subject_ranges_increase, _electrodes_exist)

# -- learning.yaml ------------------------------------------------------------------------------------------

_RESOLUTION = {"anyOf": [POSITIVE_INT, {"type": "array", "items": POSITIVE_INT, "minItems": 1}],
               "message": "must be an integer >= 1 or a list of them, got {value!r}"}

TILES_SCHEMA = section({
    "num_signals": POSITIVE_INT,
    "levels": {"type": "array", "minItems": 1,
               "items": section({"tilings": POSITIVE_INT, "resolution": _RESOLUTION})},
    "history": POSITIVE_INT,
    "memory_size": {"anyOf": [POSITIVE_INT, {"type": "null"}],
                    "message": "must be an integer >= 1 or null, got {value!r}"},
    "hash_seed": NON_NEGATIVE_INT,
    "offsets": {"enum": ["uniform", "asymmetric"]},
    "bias": FLAG,
}, optional=("history", "memory_size", "hash_seed", "offsets", "bias"))

_TRACES = {"trace_cutoff": POSITIVE, "trace_cull_interval": POSITIVE_INT}

_ACRL = section({
    "alpha_v": POSITIVE, "alpha_mu": POSITIVE, "alpha_sigma_over_alpha_mu": POSITIVE,
    "gamma": FRACTION, "lambda": FRACTION, "sigma_c": POSITIVE, "sigma_min": POSITIVE,
    "sigma_max": POSITIVE, **_TRACES,
    "step_decay_updates": {"anyOf": [POSITIVE, {"type": "null"}],
                           "message": "must be updates > 0 or null (constant steps), got {value!r}"},
    "step_decay_floor": FRACTION, "step_decay_critic": FLAG,
}, optional=acrl.OPTIONAL_KEYS)

_TD = section({
    "alpha": POSITIVE, "gamma": FRACTION, "lambda": FRACTION, "true_online": FLAG, **_TRACES,
}, optional=td.OPTIONAL_KEYS)

PRESET_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "required": ["tiles"],
    "properties": {"description": {"type": "string"}, "tiles": TILES_SCHEMA, "acrl": _ACRL, "td": _TD},
    "allOf": [{"anyOf": [{"required": ["acrl"]}, {"required": ["td"]}],
               "message": "needs an 'acrl' or a 'td' section"}],
}

LEARNING_SCHEMA = {"type": "object", "minProperties": 1, "additionalProperties": PRESET_SCHEMA}


def _resolutions_fit_signals(data: Any) -> Iterator[Problem]:
    for name, preset in (data.items() if isinstance(data, dict) else ()):
        tiles = preset.get("tiles") if isinstance(preset, dict) else None
        if not isinstance(tiles, dict) or not isinstance(tiles.get("num_signals"), int):
            continue
        for index, level in enumerate(tiles.get("levels") or []):
            res = level.get("resolution") if isinstance(level, dict) else None
            if isinstance(res, list) and len(res) != tiles["num_signals"]:
                yield Problem((name, "tiles", "levels", index, "resolution"),
                              f"has {len(res)} entries for {tiles['num_signals']} signals")


def _sigma_max_above_min(data: Any) -> Iterator[Problem]:
    for name, preset in (data.items() if isinstance(data, dict) else ()):
        acrl = preset.get("acrl") if isinstance(preset, dict) else None
        if not isinstance(acrl, dict):
            continue
        lo, hi = acrl.get("sigma_min"), acrl.get("sigma_max")
        if isinstance(lo, (int, float)) and isinstance(hi, (int, float)) and not hi > lo:
            yield Problem((name, "acrl", "sigma_max"), f"must be above sigma_min ({lo!r}), got {hi!r}")


LEARNING_RULES = (_resolutions_fit_signals, _sigma_max_above_min)

#: The schema and rules of each of the package's configuration files.
FILES = {
    "lfd.yaml": (LFD_SCHEMA, LFD_RULES),
    "subject.yaml": (SUBJECT_SCHEMA, SUBJECT_RULES),
    "learning.yaml": (LEARNING_SCHEMA, LEARNING_RULES),
}
