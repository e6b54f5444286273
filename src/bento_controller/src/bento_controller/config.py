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
Every problem found is reported at once, each naming the joint (or ``bus``) and what is wrong, so a
bad file is fixed in one pass rather than one error per start-up.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import yaml

from bento_controller import control_table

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

BUS_DEFAULTS: dict[str, Any] = {
    "diagnostics_rate": 1.0,
    "return_delay_us": None,
    "torque_on_start": True,
    "torque_on_speed": 0.06,
    "temperature_warn": 65.0,
    "temperature_error": 80.0,
    "comm_timeout": None,
    "reconnect_backoff": [0.1, 2.0],
}
BUS_REQUIRED = ("port", "baud", "protocol", "loop_rate", "publish_rate", "shutdown", "watchdog_timeout")
JOINT_REQUIRED = ("name", "id", "model", "min", "max", "direction", "offset", "max_velocity",
                  "default_speed", "tolerance")


class ConfigError(ValueError):
    """The arm configuration cannot be used; ``problems`` lists every reason."""

    def __init__(self, problems: Sequence[str]):
        self.problems = list(problems)
        super().__init__("invalid arm configuration:\n  " + "\n  ".join(self.problems))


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
        bus = BusConfig(**{**self.bus.__dict__, "port": port})
        return ArmConfig(bus=bus, joints=self.joints)


def load_arm_config(source: str | os.PathLike | Mapping[str, Any]) -> ArmConfig:
    """Read and validate an arm configuration from a YAML path or an already-parsed mapping."""
    if isinstance(source, Mapping):
        data: Any = source
    else:
        try:
            with open(source) as stream:
                data = yaml.safe_load(stream)
        except OSError as exc:
            raise ConfigError([f"cannot read {source}: {exc.strerror}"]) from exc
        except yaml.YAMLError as exc:
            raise ConfigError([f"{source} is not valid YAML: {exc}"]) from exc
    if not isinstance(data, Mapping):
        raise ConfigError(["the configuration must be a mapping with 'bus' and 'joints'"])
    problems: list[str] = []
    bus = _parse_bus(data.get("bus"), problems)
    joints = _parse_joints(data.get("joints"), problems)
    if problems:
        raise ConfigError(problems)
    assert bus is not None
    return ArmConfig(bus=bus, joints=tuple(joints))


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _integer(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _check_keys(where: str, entry: Mapping[str, Any], required: Sequence[str],
                optional: Sequence[str], problems: list[str]) -> bool:
    missing = [k for k in required if k not in entry]
    unknown = sorted(str(k) for k in entry if k not in required and k not in optional)
    for key in missing:
        problems.append(f"{where}: missing field '{key}'")
    for key in unknown:
        problems.append(f"{where}: unknown field '{key}'")
    return not missing


def _parse_bus(entry: Any, problems: list[str]) -> BusConfig | None:
    if not isinstance(entry, Mapping):
        problems.append("bus: missing or not a mapping")
        return None
    if not _check_keys("bus", entry, BUS_REQUIRED, tuple(BUS_DEFAULTS), problems):
        return None
    values = {**BUS_DEFAULTS, **entry}
    start = len(problems)

    def bad(message: str) -> None:
        problems.append(f"bus: {message}")

    if not isinstance(values["port"], str) or not values["port"]:
        bad(f"port must be a device path, got {values['port']!r}")
    if values["baud"] not in BAUD_RATES or not _integer(values["baud"]):
        bad(f"baud {values['baud']!r} is not one of {', '.join(str(b) for b in BAUD_RATES)}")
    protocol = values["protocol"]
    if isinstance(protocol, str):
        try:
            protocol = float(protocol)
        except ValueError:
            protocol = None
    if not _number(protocol) or float(protocol) not in PROTOCOLS:
        bad(f"protocol {values['protocol']!r} is not 1.0 or 2.0")
    for key in ("loop_rate", "publish_rate", "diagnostics_rate", "watchdog_timeout", "torque_on_speed"):
        if not _number(values[key]) or values[key] <= 0:
            bad(f"{key} must be a positive number, got {values[key]!r}")
    if (_number(values["loop_rate"]) and _number(values["publish_rate"])
            and values["publish_rate"] > values["loop_rate"]):
        bad(f"publish_rate {values['publish_rate']} is above loop_rate {values['loop_rate']}")
    if _number(values["torque_on_speed"]) and values["torque_on_speed"] > VELOCITY_BOUND:
        bad(f"torque_on_speed {values['torque_on_speed']} rad/s is above {VELOCITY_BOUND} rad/s")
    if values["shutdown"] not in SHUTDOWN_BEHAVIOURS:
        bad(f"shutdown {values['shutdown']!r} is not one of {', '.join(SHUTDOWN_BEHAVIOURS)}")
    delay = values["return_delay_us"]
    if delay is not None and (not _integer(delay) or not 0 <= delay <= RETURN_DELAY_MAX_US or delay % 2):
        bad(f"return_delay_us {delay!r} must be null or an even number of microseconds in "
            f"0-{RETURN_DELAY_MAX_US}")
    if not isinstance(values["torque_on_start"], bool):
        bad(f"torque_on_start must be true or false, got {values['torque_on_start']!r}")
    for key in ("temperature_warn", "temperature_error"):
        if not _number(values[key]):
            bad(f"{key} must be a number, got {values[key]!r}")
    if (_number(values["temperature_warn"]) and _number(values["temperature_error"])
            and values["temperature_warn"] > values["temperature_error"]):
        bad("temperature_warn is above temperature_error")
    timeout = values["comm_timeout"]
    if timeout is not None and (not _number(timeout) or timeout <= 0):
        bad(f"comm_timeout {timeout!r} must be null or a positive number of seconds")
    backoff = values["reconnect_backoff"]
    if (not isinstance(backoff, (list, tuple)) or len(backoff) != 2 or not all(_number(b) for b in backoff)
            or not 0 < backoff[0] <= backoff[1]):
        bad(f"reconnect_backoff {backoff!r} must be [first, longest] seconds with 0 < first <= longest")
    if len(problems) > start:
        return None
    return BusConfig(
        port=values["port"], baud=int(values["baud"]), protocol=float(protocol),
        loop_rate=float(values["loop_rate"]), publish_rate=float(values["publish_rate"]),
        shutdown=values["shutdown"], watchdog_timeout=float(values["watchdog_timeout"]),
        diagnostics_rate=float(values["diagnostics_rate"]),
        return_delay_us=None if delay is None else int(delay),
        torque_on_start=values["torque_on_start"],
        torque_on_speed=float(values["torque_on_speed"]),
        temperature_warn=float(values["temperature_warn"]),
        temperature_error=float(values["temperature_error"]),
        comm_timeout=None if timeout is None else float(timeout),
        reconnect_backoff=(float(backoff[0]), float(backoff[1])),
    )


def _parse_joints(entries: Any, problems: list[str]) -> list[JointConfig]:
    if not isinstance(entries, (list, tuple)) or not entries:
        problems.append("joints: missing, empty or not a list")
        return []
    joints: list[JointConfig] = []
    names: dict[str, int] = {}
    ids: dict[int, str] = {}
    for index, entry in enumerate(entries):
        label = f"joint #{index + 1}"
        if not isinstance(entry, Mapping):
            problems.append(f"{label}: not a mapping")
            continue
        if isinstance(entry.get("name"), str) and entry["name"]:
            label = f"joint '{entry['name']}'"
        joint = _parse_joint(label, entry, problems)
        if joint is None:
            continue
        if joint.name in names:
            problems.append(f"{label}: duplicate name (also joint #{names[joint.name] + 1})")
        else:
            names[joint.name] = index
        if joint.id in ids:
            problems.append(f"{label}: duplicate id {joint.id} (also joint '{ids[joint.id]}')")
        else:
            ids[joint.id] = joint.name
        joints.append(joint)
    return joints


def _parse_joint(label: str, entry: Mapping[str, Any], problems: list[str]) -> JointConfig | None:
    if not _check_keys(label, entry, JOINT_REQUIRED, (), problems):
        return None
    start = len(problems)

    def bad(message: str) -> None:
        problems.append(f"{label}: {message}")

    if not isinstance(entry["name"], str) or not entry["name"]:
        bad(f"name must be a non-empty string, got {entry['name']!r}")
    if not _integer(entry["id"]) or not ID_MIN <= entry["id"] <= ID_MAX:
        bad(f"id {entry['id']!r} is not an integer in {ID_MIN}-{ID_MAX}")
    try:
        model = control_table.normalize_model(entry["model"])
    except ValueError:
        model = None
        bad(f"unknown model {entry['model']!r} (known: {', '.join(control_table.MODELS)})")
    for key in ("min", "max"):
        if not _integer(entry[key]) or not TICKS_MIN <= entry[key] <= TICKS_MAX:
            bad(f"{key} {entry[key]!r} is outside {TICKS_MIN}-{TICKS_MAX} ticks")
    if _integer(entry["min"]) and _integer(entry["max"]) and entry["min"] >= entry["max"]:
        bad(f"min {entry['min']} is not below max {entry['max']}")
    if entry["direction"] not in (1, -1) or isinstance(entry["direction"], bool):
        bad(f"direction {entry['direction']!r} is not 1 or -1")
    if not _number(entry["offset"]):
        bad(f"offset {entry['offset']!r} is not a finite number of radians")
    max_velocity = entry["max_velocity"]
    if not _number(max_velocity) or not 0 < max_velocity <= VELOCITY_BOUND:
        bad(f"max_velocity {max_velocity!r} must be above 0 and at most {VELOCITY_BOUND} rad/s")
    speed = entry["default_speed"]
    if not _number(speed) or speed <= 0:
        bad(f"default_speed {speed!r} must be a positive number of rad/s")
    elif _number(max_velocity) and speed > max_velocity:
        bad(f"default_speed {speed} is above max_velocity {max_velocity}")
    if not _number(entry["tolerance"]) or entry["tolerance"] <= 0:
        bad(f"tolerance {entry['tolerance']!r} must be a positive number of radians")
    if len(problems) > start:
        return None
    return JointConfig(
        name=entry["name"], id=int(entry["id"]), model=model, min=int(entry["min"]), max=int(entry["max"]),
        direction=int(entry["direction"]), offset=float(entry["offset"]),
        max_velocity=float(max_velocity), default_speed=float(speed), tolerance=float(entry["tolerance"]),
    )
