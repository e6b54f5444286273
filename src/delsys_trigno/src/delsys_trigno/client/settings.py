"""The trigno node's settings: their schema, their shipped defaults, and the checked result.

Every default is that of the shipped preset ``config/trigno.yaml`` (read once, checked against the
same schema); the parameters a node is given are checked against it before anything connects, and
every problem is named with its parameter, e.g. ``~max_slew: must be at least 0, got -1``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Mapping

from bento_common.sample_clock import SampleClock
from bento_common.validation import (
    FLAG,
    NON_NEGATIVE,
    POSITIVE,
    POSITIVE_INT,
    ConfigError,
    check,
    read_yaml_mapping,
    validate,
)
from delsys_trigno.client.stream import StreamTracker
from delsys_trigno.config import SENSOR_NUMBER, connection_schema, preset_path
from delsys_trigno.protocol import (
    AUX_SAMPLES_PER_FRAME,
    EMG_SAMPLES_PER_FRAME,
    FRAME_INTERVAL,
    SENSOR_COUNT,
    STREAMS,
)

PRESET = "trigno.yaml"

_FLAG_OR_KEEP = {"type": ["boolean", "null"]}

SCHEMA: dict = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        **connection_schema(listening=False),
        "sensors": {"type": "array", "items": SENSOR_NUMBER},
        "emg_stream": {"enum": ["emg", "im_emg", ""]},
        "acc": FLAG,
        # YAML 1.1 reads an unquoted on/off as a boolean.
        "imu": {"enum": ["auto", "on", "off", True, False],
                "message": "{value!r} is not one of 'auto', 'on', 'off'"},
        "backwards_compatibility": _FLAG_OR_KEEP,
        "upsample": _FLAG_OR_KEEP,
        "little_endian": FLAG,
        "emg_batch_size": POSITIVE_INT,
        "aux_batch_size": POSITIVE_INT,
        "frame_id": {"type": "string"},
        "ports_param": {"type": "string"},
        "ports_timeout": POSITIVE,
        **{name: POSITIVE for name in (
            "connect_timeout", "command_timeout", "start_timeout", "stop_timeout", "stall_timeout",
            "reconnect_after_stall", "backoff_initial", "backoff_max", "gap_threshold", "gap_confirm",
            "clock_window", "emg_range", "aux_limit", "diagnostics_period")},
        **{name: NON_NEGATIVE for name in ("max_slew", "catch_up_slew", "latency")},
        "realign_after": POSITIVE_INT,
        "resume_after_stopped": FLAG,
    },
}


def read_file(path: str) -> dict:
    """A trigno node preset (a file like config/trigno.yaml), checked; ConfigError names the file."""
    data = read_yaml_mapping(path, "trigno preset")
    check(data, SCHEMA, source=path, what="trigno preset")
    return data


def _read_defaults() -> dict:
    path = preset_path(PRESET)
    data = read_file(path)
    missing = [key for key in SCHEMA["properties"] if key not in data]
    if missing:
        raise ConfigError([f"{key}: missing (the shipped preset holds every default)" for key in missing],
                          path, "trigno preset")
    return data


DEFAULTS = _read_defaults()


def _default(key: str) -> Any:
    value = DEFAULTS[key]
    return field(default_factory=lambda: list(value)) if isinstance(value, list) else value


@dataclass
class StreamerConfig:
    """What the streamer connects to and how it accounts for samples; defaults from the preset."""

    host: str = _default("host")
    command_port: int = _default("command_port")
    ports: dict = field(default_factory=lambda: {name: DEFAULTS[f"{name}_port"] for name in STREAMS})
    emg_stream: str = _default("emg_stream")
    acc: bool = _default("acc")
    imu: str = _default("imu")
    # Which sensors are queried at connect; the node publishes those of PublishOptions.sensors.
    sensors: list = field(default_factory=lambda: list(range(1, SENSOR_COUNT + 1)))
    backwards_compatibility: bool | None = _default("backwards_compatibility")
    upsample: bool | None = _default("upsample")
    little_endian: bool = _default("little_endian")
    connect_timeout: float = _default("connect_timeout")
    command_timeout: float = _default("command_timeout")
    start_timeout: float = _default("start_timeout")
    stop_timeout: float = _default("stop_timeout")
    stall_timeout: float = _default("stall_timeout")
    reconnect_after_stall: float = _default("reconnect_after_stall")
    backoff_initial: float = _default("backoff_initial")
    backoff_max: float = _default("backoff_max")
    gap_threshold: float = _default("gap_threshold")
    gap_confirm: float = _default("gap_confirm")
    clock_window: float = _default("clock_window")
    max_slew: float = _default("max_slew")
    catch_up_slew: float = _default("catch_up_slew")
    latency: float = _default("latency")
    # Nominal rates, used only when the server does not answer FRAME INTERVAL? / MAX SAMPLES.
    emg_rate: float = EMG_SAMPLES_PER_FRAME / FRAME_INTERVAL
    aux_rate: float = AUX_SAMPLES_PER_FRAME / FRAME_INTERVAL
    emg_range: float = _default("emg_range")
    aux_limit: float = _default("aux_limit")
    realign_after: int = _default("realign_after")
    resume_after_stopped: bool = _default("resume_after_stopped")

    def clock(self, rate: float) -> SampleClock:
        """A sample clock with this stamp filter."""
        return SampleClock(rate, self.clock_window, self.max_slew, self.catch_up_slew, self.latency)

    def tracker(self, rate: float, samples_per_frame: int) -> StreamTracker:
        """A stream's sample accounting with these gap and stamp-filter settings."""
        return StreamTracker(rate, samples_per_frame, self.gap_threshold, self.clock_window, self.max_slew,
                             self.latency, self.gap_confirm, self.catch_up_slew)


@dataclass
class PublishOptions:
    sensors: tuple = tuple(DEFAULTS["sensors"])  # empty = every paired sensor
    emg_batch_size: int = _default("emg_batch_size")
    aux_batch_size: int = _default("aux_batch_size")
    frame_id: str = _default("frame_id")
    diagnostics_period: float = _default("diagnostics_period")


def problems(params: Mapping[str, Any]) -> list[str]:
    """Every problem of a set of node parameters, each as ``~key: what is wrong``."""
    return ["~" + text for text in validate(dict(params), SCHEMA)]


def from_params(params: Mapping[str, Any], source: str = "") -> tuple[StreamerConfig, PublishOptions]:
    """The streamer and publishing settings from the node's private parameters; the rest from the preset.

    Raises ConfigError listing every wrong parameter (``source`` names where they came from).
    """
    found = problems(params)
    if found:
        raise ConfigError(found, source or None, "trigno parameters")
    values = {**DEFAULTS, **dict(params)}
    if isinstance(values["imu"], bool):
        values["imu"] = "on" if values["imu"] else "off"
    config = StreamerConfig()
    config.ports = {name: values[f"{name}_port"] for name in STREAMS}
    for f in fields(config):
        if f.name in values and f.name not in ("ports", "sensors"):
            setattr(config, f.name, _number(f.type, values[f.name]))
    options = PublishOptions(sensors=tuple(sorted(set(values["sensors"]))))
    for f in fields(options):
        if f.name != "sensors":
            setattr(options, f.name, _number(f.type, values[f.name]))
    return config, options


def _number(annotation: Any, value: Any) -> Any:
    """YAML and rosparam give 1 for 1.0: a float setting is stored as a float."""
    return float(value) if annotation in ("float", float) and isinstance(value, int) else value
