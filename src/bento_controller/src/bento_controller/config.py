"""Arm configuration: which servos are on the bus, how they map to joints, and the bus settings.

The same schema is read from a YAML file (``load_arm_config("config/bento_arm.yaml")``) and from the
parameter server (the launch file ``rosparam load``s the YAML into the driver's namespace, and the
node passes ``{"bus": ..., "joints": ...}``). The servo-bus emulator builds its servos from it too.

Schema (units in brackets; keys marked * are optional, with the default shown)::

    bus:
      port: /dev/bento_arm        # serial device of the U2D2 / USB2Dynamixel
      baud: 1000000               # [bit/s], one the servos and the SDK both support
      protocol: 1.0               # 1.0 (MX firmware 1.x) or 2.0 (MX(2.0) firmware)
      loop_rate: 200              # bus cycles per second (one state read + one sync write each) [Hz]
      publish_rate: 50            # joint_states / motor_states rate [Hz], <= loop_rate; published from
                                  #   the first cycle of each period, so a divisor gives even spacing
      diagnostics_rate: 1.0       # * /diagnostics rate [Hz]
      return_delay_us: 0          # * write Return Delay Time [us, 0-508, even] at start-up; leave out
                                  #   (or null in a file) to keep the servos' own
      shutdown: hold              # what the arm does when the driver stops: hold | torque_off
      watchdog_timeout: 0.25      # a VELOCITY command older than this is replaced by a hold [s]
      velocity_horizon: 0.1       # * a VELOCITY goal leads the present position by |v| x this [s],
                                  #   so a stalled driver leaves goals the servos stop at within it
      torque_on_start: true       # * do a safe torque-on at start-up and after a reconnect
      torque_on_speed: 0.06       # * speed of the goal = present position step of a safe torque-on [rad/s]
      temperature_warn: 65        # * diagnostics WARN at or above [degC]
      temperature_error: 80       # * diagnostics ERROR at or above [degC]
      comm_timeout: 0.01          # * status reply timeout [s]; leave out for the SDK's own (about 34 ms)
      reconnect_backoff: [0.1, 2.0]  # * first and longest wait between reconnect attempts [s]
    joints:                       # one entry per servo, in bus order
      - name: shoulder_rotation   # joint name used on every topic
        id: 1                     # Dynamixel ID [1-252]
        model: MX-64              # MX-28 | MX-64 | MX-106 (the protocol picks the firmware's
                                  # Model Number, checked at start-up)
        min: 1028                 # lowest commanded Goal Position [ticks, 0-4095]
        max: 3073                 # highest commanded Goal Position [ticks, 0-4095], > min
        direction: 1              # +1 or -1: sign of the joint angle relative to the servo's ticks
        offset: 0.0               # joint angle at tick 2048 [rad]
        max_velocity: 1.79        # speed cap [rad/s], at most 2.0
        default_speed: 0.80       # speed of POSITION commands [rad/s], <= max_velocity
        tolerance: 0.02           # |position - goal| that counts as reached [rad]

The parameter server cannot hold null, so optional keys are left out there rather than set to null.
Validation is ``bento_common.validation``'s: :data:`ARM_SCHEMA` for structure, types and ranges,
:data:`ARM_RULES` for what relates two keys (min below max, an id used twice). Every problem is
listed at once, in the order of the file, so a bad file is fixed in one pass.
"""

from __future__ import annotations

import math
import os
from dataclasses import MISSING, dataclass, field, fields
from typing import Any, Iterator, Mapping

from bento_common.validation import NUMBER, POSITIVE, ConfigError, Problem, check, read_yaml_mapping
from bento_controller import control_table

__all__ = ["ARM_RULES", "ARM_SCHEMA", "VELOCITY_BOUND", "ArmConfig", "BusConfig", "ConfigError",
           "JointConfig", "load_arm_config", "node_arm_config", "read_arm_file", "validate_arm"]

WHAT = "arm configuration"
PROTOCOLS = control_table.PROTOCOLS
SHUTDOWN_BEHAVIOURS = ("hold", "torque_off")
# Rates the SDK's PortHandler accepts (anything else makes setBaudRate fail).
BAUD_RATES = (9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000,
              1152000, 2000000, 2500000, 3000000, 3500000, 4000000)
TICKS_MIN = control_table.MIN_TICK
TICKS_MAX = control_table.MAX_TICK
ID_MIN = 1
ID_MAX = 252
# The bound every learner and mapping in the stack respects; a configuration may only narrow it.
VELOCITY_BOUND = 2.0  # [rad/s]
RETURN_DELAY_MAX_US = 508
# How far ahead of the present position a VELOCITY goal may lead, in time at the commanded speed [s].
VELOCITY_HORIZON_RANGE = (0.02, 1.0)

@dataclass(frozen=True)
class BusConfig:
    port: str
    baud: int
    protocol: float
    loop_rate: float
    publish_rate: float
    shutdown: str
    watchdog_timeout: float
    diagnostics_rate: float = 1.0
    return_delay_us: int | None = None
    torque_on_start: bool = True
    torque_on_speed: float = 0.06
    temperature_warn: float = 65.0
    temperature_error: float = 80.0
    comm_timeout: float | None = None
    reconnect_backoff: tuple[float, float] = (0.1, 2.0)
    velocity_horizon: float = 0.1


@dataclass(frozen=True)
class JointConfig:
    name: str
    id: int
    model: str
    min: int
    max: int
    direction: int
    offset: float
    max_velocity: float
    default_speed: float
    tolerance: float


@dataclass(frozen=True)
class ArmConfig:
    bus: BusConfig
    joints: tuple[JointConfig, ...]
    _by_name: dict[str, JointConfig] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._by_name.update({j.name: j for j in self.joints})

    @property
    def names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def ids(self) -> list[int]:
        return [j.id for j in self.joints]

    def joint(self, name: str) -> JointConfig:
        return self._by_name[name]

    def with_port(self, port: str) -> ArmConfig:
        """The same arm on another serial device (launch-file override, emulator pty)."""
        return self.with_bus(port=port)

    def with_bus(self, **changes: Any) -> ArmConfig:
        """The same arm with some bus settings changed (launch-file overrides)."""
        bus = BusConfig(**{**self.bus.__dict__, **changes})
        return ArmConfig(bus=bus, joints=self.joints)


# The optional bus settings and their defaults: BusConfig's, the one place they are written.
BUS_DEFAULTS: dict[str, Any] = {f.name: f.default for f in fields(BusConfig) if f.default is not MISSING}

_TICK = {"type": "integer", "minimum": TICKS_MIN, "maximum": TICKS_MAX,
         "message": f"{{value!r}} is outside {TICKS_MIN}-{TICKS_MAX} ticks"}

BUS_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": ["port", "baud", "protocol", "loop_rate", "publish_rate", "shutdown", "watchdog_timeout"],
    "additionalProperties": False,
    "properties": {
        "port": {"type": "string", "minLength": 1, "message": "must be a device path, got {value!r}"},
        "baud": {"type": "integer", "enum": list(BAUD_RATES),
                 "message": "{value!r} is not one of " + ", ".join(str(b) for b in BAUD_RATES)},
        # "2.0" as a string too: a launch-file <param> gives strings.
        "protocol": {"enum": [*PROTOCOLS, *(f"{p:.1f}" for p in PROTOCOLS)],
                     "message": "{value!r} is not 1.0 or 2.0"},
        "loop_rate": POSITIVE,
        "publish_rate": POSITIVE,
        "diagnostics_rate": POSITIVE,
        "return_delay_us": {"type": ["integer", "null"], "minimum": 0, "maximum": RETURN_DELAY_MAX_US,
                            "multipleOf": 2, "message": "{value!r} must be null or an even number of "
                            f"microseconds in 0-{RETURN_DELAY_MAX_US}"},
        "shutdown": {"enum": list(SHUTDOWN_BEHAVIOURS)},
        "watchdog_timeout": POSITIVE,
        "torque_on_start": {"type": "boolean"},
        "torque_on_speed": {"type": "number", "exclusiveMinimum": 0, "maximum": VELOCITY_BOUND},
        "temperature_warn": NUMBER,
        "temperature_error": NUMBER,
        "comm_timeout": {"type": ["number", "null"], "exclusiveMinimum": 0,
                         "message": "{value!r} must be null or a positive number of seconds"},
        "velocity_horizon": {"type": "number", "minimum": VELOCITY_HORIZON_RANGE[0],
                             "maximum": VELOCITY_HORIZON_RANGE[1],
                             "message": "{value!r} must be "
                             f"{VELOCITY_HORIZON_RANGE[0]:g}-{VELOCITY_HORIZON_RANGE[1]:g} s"},
        "reconnect_backoff": {"type": "array", "minItems": 2, "maxItems": 2, "items": POSITIVE,
                              "message": "{value!r} must be [first, longest] seconds, both positive"},
    },
}

JOINT_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": ["name", "id", "model", "min", "max", "direction", "offset", "max_velocity",
                 "default_speed", "tolerance"],
    "additionalProperties": False,
    "properties": {
        "name": {"type": "string", "minLength": 1, "message": "must be a non-empty string, got {value!r}"},
        "id": {"type": "integer", "minimum": ID_MIN, "maximum": ID_MAX,
               "message": f"{{value!r}} is not an integer in {ID_MIN}-{ID_MAX}"},
        "model": {"type": "string"},  # the known names and their spellings: _known_models
        "min": _TICK,
        "max": _TICK,
        "direction": {"type": "integer", "enum": [1, -1], "message": "{value!r} is not 1 or -1"},
        "offset": {"type": "number", "message": "{value!r} is not a number of radians"},
        "max_velocity": {"type": "number", "exclusiveMinimum": 0, "maximum": VELOCITY_BOUND,
                         "message": f"{{value!r}} must be above 0 and at most {VELOCITY_BOUND} rad/s"},
        "default_speed": {"type": "number", "exclusiveMinimum": 0,
                          "message": "{value!r} must be a positive number of rad/s"},
        "tolerance": {"type": "number", "exclusiveMinimum": 0,
                      "message": "{value!r} must be a positive number of radians"},
    },
}

ARM_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": ["bus", "joints"],
    "additionalProperties": False,
    "properties": {
        "bus": BUS_SCHEMA,
        "joints": {"type": "array", "minItems": 1, "items": JOINT_SCHEMA,
                   "message": "must be a non-empty list of joints"},
    },
}


def _real(value: Any) -> bool:
    """A number the schema accepted (rules run on unchecked data too, so they test types themselves)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _bus_rules(data: Any) -> Iterator[Problem]:
    bus = data.get("bus") if isinstance(data, Mapping) else None
    if not isinstance(bus, Mapping):
        return
    loop, publish = bus.get("loop_rate"), bus.get("publish_rate")
    if _real(loop) and _real(publish) and publish > loop:
        yield Problem(("bus", "publish_rate"), f"{publish} is above loop_rate {loop}")
    horizon = bus.get("velocity_horizon", BUS_DEFAULTS["velocity_horizon"])
    if _real(loop) and loop > 0 and _real(horizon) and horizon < 2.0 / loop:
        yield Problem(("bus", "velocity_horizon"), f"{horizon} s is shorter than two bus cycles at "
                      f"loop_rate {loop}: the joints would stop between goal refreshes")
    warn = bus.get("temperature_warn", BUS_DEFAULTS["temperature_warn"])
    error = bus.get("temperature_error", BUS_DEFAULTS["temperature_error"])
    if _real(warn) and _real(error) and warn > error:
        yield Problem(("bus", "temperature_warn"), f"{warn} is above temperature_error {error}")
    backoff = bus.get("reconnect_backoff")
    if isinstance(backoff, list) and len(backoff) == 2 and all(_real(b) for b in backoff) \
            and backoff[0] > backoff[1]:
        yield Problem(("bus", "reconnect_backoff"), f"first {backoff[0]} is above longest {backoff[1]}")


def _joints(data: Any) -> list[tuple[int, Mapping[str, Any]]]:
    joints = data.get("joints") if isinstance(data, Mapping) else None
    if not isinstance(joints, list):
        return []
    return [(index, joint) for index, joint in enumerate(joints) if isinstance(joint, Mapping)]


def _joint_rules(data: Any) -> Iterator[Problem]:
    for index, joint in _joints(data):
        low, high = joint.get("min"), joint.get("max")
        if isinstance(low, int) and isinstance(high, int) and low >= high:
            yield Problem(("joints", index, "min"), f"{low} is not below max {high}")
        speed, cap = joint.get("default_speed"), joint.get("max_velocity")
        if _real(speed) and _real(cap) and cap > 0 and speed > cap:
            yield Problem(("joints", index, "default_speed"), f"{speed} is above max_velocity {cap}")
        model = joint.get("model")
        if isinstance(model, str):
            try:
                control_table.normalize_model(model)
            except ValueError:
                yield Problem(("joints", index, "model"),
                              f"unknown model {model!r} (known: {', '.join(control_table.MODELS)})")


def _label(index: int, joint: Mapping[str, Any]) -> str:
    name = joint.get("name")
    return f"joints[{index}]" + (f" ({name})" if isinstance(name, str) and name else "")


def _unique_rules(data: Any) -> Iterator[Problem]:
    """A second joint with the same name or id, whatever else is wrong with either of them."""
    for key in ("name", "id"):
        first: dict[Any, tuple[int, Mapping[str, Any]]] = {}
        for index, joint in _joints(data):
            value = joint.get(key)
            if isinstance(value, bool) or not isinstance(value, (str, int)):
                continue
            if value in first:
                other = _label(*first[value])
                yield Problem(("joints", index, key), f"duplicate {key} {value!r} (also {other})")
            else:
                first[value] = (index, joint)


ARM_RULES = (_bus_rules, _joint_rules, _unique_rules)


def validate_arm(data: Any, source: str | None = None) -> None:
    """Raise a ConfigError listing every problem of an arm configuration, in file order."""
    check(data, ARM_SCHEMA, ARM_RULES, source=source, what=WHAT)


def read_arm_file(path: str | os.PathLike) -> dict:
    return read_yaml_mapping(path, WHAT)


def load_arm_config(source: str | os.PathLike | Mapping[str, Any], name: str | None = None) -> ArmConfig:
    """Read and validate an arm configuration from a YAML path or an already-parsed mapping.

    ``name`` is what errors call a mapping's origin (a path is named by itself).
    """
    if isinstance(source, Mapping):
        data: Any = source
    else:
        data = read_arm_file(source)
        name = str(source)
    validate_arm(data, name)
    bus = {**BUS_DEFAULTS, **data["bus"]}
    delay, timeout, backoff = bus["return_delay_us"], bus["comm_timeout"], bus["reconnect_backoff"]
    return ArmConfig(
        bus=BusConfig(
            port=bus["port"], baud=int(bus["baud"]), protocol=float(bus["protocol"]),
            loop_rate=float(bus["loop_rate"]), publish_rate=float(bus["publish_rate"]),
            shutdown=bus["shutdown"], watchdog_timeout=float(bus["watchdog_timeout"]),
            diagnostics_rate=float(bus["diagnostics_rate"]),
            return_delay_us=None if delay is None else int(delay),
            torque_on_start=bus["torque_on_start"], torque_on_speed=float(bus["torque_on_speed"]),
            temperature_warn=float(bus["temperature_warn"]),
            temperature_error=float(bus["temperature_error"]),
            comm_timeout=None if timeout is None else float(timeout),
            reconnect_backoff=(float(backoff[0]), float(backoff[1])),
            velocity_horizon=float(bus["velocity_horizon"])),
        joints=tuple(
            JointConfig(
                name=j["name"], id=int(j["id"]), model=control_table.normalize_model(j["model"]),
                min=int(j["min"]), max=int(j["max"]), direction=int(j["direction"]),
                offset=float(j["offset"]), max_velocity=float(j["max_velocity"]),
                default_speed=float(j["default_speed"]), tolerance=float(j["tolerance"]))
            for j in data["joints"]),
    )


def node_arm_config(config_file: str, params: Mapping[str, Any] | None, port: str = "", shutdown: str = "",
                    namespace: str = "~", loop_rate: Any = "") -> ArmConfig:
    """The driver node's configuration: the whole of ``config_file`` when it is given (never merged
    with what an earlier launch or reload left on the parameter server), else ``params`` (``bus`` and
    ``joints``); with the launch file's ``port``, ``shutdown`` and ``loop_rate`` in place of the bus's
    own where not empty. The overrides are checked with the rest, by the same schema and rules."""
    if config_file:
        data: Any = read_arm_file(config_file)
        name = str(config_file)
    elif params is None:
        raise ConfigError([f"set {namespace}config_file (the arm YAML), or {namespace}bus and "
                           f"{namespace}joints (rosparam load a config/*.yaml into the node's namespace)"])
    else:
        data, name = params, None
    overrides = {key: value for key, value in (("port", port), ("shutdown", shutdown),
                                               ("loop_rate", _number(loop_rate))) if value not in ("", None)}
    bus = data.get("bus") if isinstance(data, Mapping) else None
    if overrides and isinstance(bus, Mapping):
        data = {**data, "bus": {**bus, **overrides}}
        given = ", ".join(f"{namespace}{key} {value!r}" for key, value in overrides.items())
        name = f"{name} with {given}" if name else f"with {given}"
    return load_arm_config(data, name)


def _number(value: Any) -> Any:
    """A launch-file argument as the number it spells, if it spells one (``$(eval ...)`` gives text)."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value
