"""Node parameters -> a checked `StreamerConfig`; wrong parameters fail with a message naming them."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Mapping

from delsys_trigno.protocol import SENSOR_COUNT, STREAMS
from delsys_trigno.streamer import StreamerConfig


@dataclass
class PublishOptions:
    sensors: tuple = ()  # empty = every paired sensor
    emg_batch_size: int = 27
    aux_batch_size: int = 2
    frame_id: str = "trigno"
    diagnostics_period: float = 1.0


class SettingsError(ValueError):
    """A parameter has the wrong type or value."""


def _convert(name: str, value: Any, default: Any) -> Any:
    if isinstance(default, bool) or (default is None and isinstance(value, bool)):
        if not isinstance(value, bool):
            raise SettingsError(f"~{name} must be true or false, got {value!r}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise SettingsError(f"~{name} must be an integer, got {value!r}")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
            raise SettingsError(f"~{name} must be a number, got {value!r}")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise SettingsError(f"~{name} must be a string, got {value!r}")
        return value
    return value


def from_params(params: Mapping[str, Any]) -> tuple[StreamerConfig, PublishOptions]:
    """Build the streamer and publishing settings from a dict of (private) parameters."""
    params = dict(params)
    config = StreamerConfig()
    options = PublishOptions()
    for spec in STREAMS.values():
        key = f"{spec.name}_port"
        if key in params:
            config.ports[spec.name] = _port(key, params.pop(key))
    if "command_port" in params:
        config.command_port = _port("command_port", params.pop("command_port"))
    if "imu" in params and isinstance(params["imu"], bool):
        params["imu"] = "on" if params["imu"] else "off"  # YAML 1.1 reads on/off as booleans
    for f in fields(config):
        if f.name in ("ports", "command_port", "sensors") or f.name not in params:
            continue
        default = getattr(config, f.name)
        value = params[f.name]
        if f.name in ("backwards_compatibility", "upsample") and value is None:
            setattr(config, f.name, None)
            continue
        setattr(config, f.name, _convert(f.name, value, default))
    for f in fields(options):
        if f.name in params and f.name != "sensors":
            setattr(options, f.name, _convert(f.name, params[f.name], getattr(options, f.name)))
    sensors = params.get("sensors", [])
    if not isinstance(sensors, (list, tuple)) or not all(
        isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= SENSOR_COUNT for n in sensors
    ):
        raise SettingsError(f"~sensors must be a list of sensor numbers 1..{SENSOR_COUNT}, got {sensors!r}")
    options.sensors = tuple(sorted(set(sensors)))
    _check(config, options)
    return config, options


def _port(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 < value < 65536:
        raise SettingsError(f"~{name} must be a TCP port number, got {value!r}")
    return value


def _check(config: StreamerConfig, options: PublishOptions) -> None:
    if config.emg_stream not in ("emg", "im_emg", ""):
        raise SettingsError(f"~emg_stream must be emg, im_emg or empty, got {config.emg_stream!r}")
    if config.imu not in ("auto", "on", "off"):
        raise SettingsError(f"~imu must be auto, on or off, got {config.imu!r}")
    if not config.host:
        raise SettingsError("~host must name the TCU computer")
    for name in ("emg_batch_size", "aux_batch_size"):
        if getattr(options, name) <= 0:
            raise SettingsError(f"~{name} must be positive")
    positive = (
        "connect_timeout",
        "command_timeout",
        "start_timeout",
        "stop_timeout",
        "stall_timeout",
        "reconnect_after_stall",
        "backoff_initial",
        "backoff_max",
        "gap_threshold",
        "gap_confirm",
        "clock_window",
        "emg_limit",
        "aux_limit",
    )
    for name in positive:
        if getattr(config, name) <= 0:
            raise SettingsError(f"~{name} must be positive, got {getattr(config, name)!r}")
    if config.max_slew < 0 or config.catch_up_slew < 0 or config.latency < 0:
        raise SettingsError("~max_slew, ~catch_up_slew and ~latency must not be negative")
    if config.realign_after < 1:
        raise SettingsError("~realign_after must be at least 1")
    if options.diagnostics_period <= 0:
        raise SettingsError("~diagnostics_period must be positive")
