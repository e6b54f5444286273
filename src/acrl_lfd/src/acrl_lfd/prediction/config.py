"""A GVF file: the state signals, where each comes from, and the GVFs that predict from them.

Signals are of three kinds, by the message they come from:

* ``joint_state``: a joint's ``position`` or ``velocity`` in a ``sensor_msgs/JointState`` topic (the
  arm's ``/bento/joint_states``, the demonstrated ``/lfd/targets``);
* ``object``: the object signal (``id``) of ``acrl_lfd/VisionObject`` (``/vision/object``);
* ``emg_differential``: ``s_a - s_b`` of two Myo pods (``myo_ros/EmgArray``, numbered from 1), each
  rectified and smoothed per sample as ``s = (1 - tau) s + tau |x|``.

Each has a ``range`` mapped to [0, 1] for the tile coder (null: the joint's limits). A GVF names its
cumulant (a signal, in its own units) and its state signals, and gives ``gamma`` per update or a
``timescale`` in seconds (``gamma = 1 - update_period / timescale``).

An optional ``tilings`` list replaces the preset's tile levels with levels that each tile only the
signals they name (a signal a level does not name gets one tile, so the level ignores it). A tiling of all
the signals at once is visited too rarely to learn from in one pass of a short session; levels that
join the object with each subset of the other signals generalize over whatever does not matter at the
moment, while the conjunction of them all keeps the detail (docs/vision_gvf.md).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from typing import Any, Iterator, Mapping

from acrl_lfd.schemas import list_entries
from bento_common.validation import (
    FLAG,
    FRACTION,
    NAME,
    POSITIVE,
    POSITIVE_INT,
    Problem,
    check,
    read_yaml_mapping,
)

KINDS = ("joint_state", "object", "emg_differential")
#: How predict scores a run when the file has no ``evaluation`` section: windows [s], the NRMSE under
#: which a window counts as accurate, and how little of a return may be cut off by the recording's end.
EVALUATION_DEFAULTS = {"window": 60.0, "accurate_nrmse": 0.3, "return_tolerance": 0.01}

_RANGE = {
    "anyOf": [{"type": "null"}, {"type": "array", "minItems": 2, "maxItems": 2, "items": {"type": "number"}}],
    "message": "{value!r} is not null or a [lo, hi] pair",
}

SCHEMA: dict = {
    "type": "object",
    "required": ["update_period", "preset", "signals", "gvfs"],
    "additionalProperties": False,
    "properties": {
        "update_period": {"type": "number", "exclusiveMinimum": 0.0, "maximum": 10.0},
        "preset": NAME,
        "arm_config": NAME,
        "tilings": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["tilings", "resolution"],
                "additionalProperties": False,
                "properties": {
                    "tilings": POSITIVE_INT,
                    "resolution": {
                        "type": "object",
                        "minProperties": 1,
                        "additionalProperties": POSITIVE_INT,
                        "message": "resolution {value!r} is not a mapping of signal names to tile counts",
                    },
                },
            },
        },
        "evaluation": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "window": POSITIVE,
                "accurate_nrmse": POSITIVE,
                "return_tolerance": {"type": "number", "exclusiveMinimum": 0.0, "exclusiveMaximum": 1.0},
            },
        },
        "signals": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": {
                "type": "object",
                "required": ["kind", "topic"],
                "additionalProperties": False,
                "properties": {
                    "kind": {"enum": list(KINDS)},
                    "topic": {
                        "type": "string",
                        "pattern": "^/",
                        "message": "topic {value!r} must start with /",
                    },
                    "joint": NAME,
                    "field": {"enum": ["position", "velocity"]},
                    "channels": {
                        "type": "array",
                        "minItems": 2,
                        "maxItems": 2,
                        "items": {"type": "integer", "minimum": 1, "maximum": 64},
                    },
                    "tau": {"type": "number", "exclusiveMinimum": 0.0, "maximum": 1.0},
                    "range": _RANGE,
                },
            },
        },
        "gvfs": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["name", "cumulant", "lambda", "alpha", "signals"],
                "additionalProperties": False,
                "properties": {
                    "name": NAME,
                    "cumulant": NAME,
                    "gamma": {"type": "number", "minimum": 0.0, "exclusiveMaximum": 1.0},
                    "timescale": POSITIVE,
                    "lambda": FRACTION,
                    "alpha": POSITIVE,
                    "true_online": FLAG,
                    "signals": {"type": "array", "minItems": 1, "items": {"type": "string"}},
                },
            },
        },
    },
}


def _signals(data: Any) -> dict:
    signals = data.get("signals") if isinstance(data, dict) else None
    return signals if isinstance(signals, dict) else {}


def _kind_fields(data: Any) -> Iterator[Problem]:
    needs = {"joint_state": ("joint", "field"), "emg_differential": ("channels", "tau"), "object": ()}
    for name, spec in _signals(data).items():
        if not isinstance(spec, dict) or spec.get("kind") not in needs:
            continue
        for key in needs[spec["kind"]]:
            if key not in spec:
                yield Problem(("signals", name), f"a {spec['kind']} signal needs {key!r}")
        if spec.get("range") is None and spec["kind"] != "joint_state" and "range" in spec:
            yield Problem(
                ("signals", name, "range"), "only joint_state signals can take the joint's limits (null)"
            )
        if "range" not in spec:
            yield Problem(("signals", name), "missing 'range' (null: the joint's limits)")
        pair = spec.get("range")
        if (
            isinstance(pair, list)
            and len(pair) == 2
            and all(isinstance(v, (int, float)) for v in pair)
            and not pair[0] < pair[1]
        ):
            yield Problem(("signals", name, "range"), f"lo {pair[0]} is not below hi {pair[1]}")


def _gvf_references(data: Any) -> Iterator[Problem]:
    known = set(_signals(data))
    seen: dict = {}
    for index, gvf in list_entries(data, "gvfs"):
        name = gvf.get("name")
        if isinstance(name, str):
            if name in seen:
                yield Problem(
                    ("gvfs", index, "name"), f"name {name!r} is used twice (also gvfs[{seen[name]}])"
                )
            seen.setdefault(name, index)
        cumulant = gvf.get("cumulant")
        if isinstance(cumulant, str) and cumulant not in known:
            yield Problem(("gvfs", index, "cumulant"), f"no signal {cumulant!r}")
        for k, signal in enumerate(gvf.get("signals") or []):
            if isinstance(signal, str) and signal not in known:
                yield Problem(("gvfs", index, "signals", k), f"no signal {signal!r}")
        if ("gamma" in gvf) == ("timescale" in gvf):
            yield Problem(("gvfs", index), "give exactly one of gamma and timescale")


def _tiling_references(data: Any) -> Iterator[Problem]:
    known = set(_signals(data))
    used = {s for _, gvf in list_entries(data, "gvfs") for s in (gvf.get("signals") or [])
            if isinstance(s, str)}
    levels = data.get("tilings") if isinstance(data, dict) else None
    for index, level in enumerate(levels if isinstance(levels, list) else []):
        resolution = level.get("resolution") if isinstance(level, dict) else None
        for name in resolution if isinstance(resolution, dict) else {}:
            if name not in known:
                yield Problem(("tilings", index, "resolution", name), f"no signal {name!r}")
            elif name not in used:
                yield Problem(("tilings", index, "resolution", name), f"no GVF reads signal {name!r}")


RULES = (_kind_fields, _gvf_references, _tiling_references)


@dataclass(frozen=True)
class SignalSpec:
    name: str
    kind: str
    topic: str
    joint: str = ""
    field: str = "position"
    channels: tuple = ()
    tau: float = 0.0
    range: tuple | None = None  # None until resolved from the joint limits


@dataclass(frozen=True)
class GvfSpec:
    name: str
    cumulant: str
    gamma: float
    lambda_: float
    alpha: float  # numerator: divided by the number of active features
    signals: tuple
    true_online: bool = False  # true online TD(lambda) (dutch traces) instead of accumulating traces

    def group_key(self) -> tuple:
        """GVFs with equal keys share one tile coder and one learner group."""
        return (self.signals, self.gamma, self.lambda_, self.alpha, self.true_online)


@dataclass(frozen=True)
class TilingLevel:
    """``tilings`` tilings over the signals named in ``resolution`` (name -> tiles along it)."""

    tilings: int
    resolution: tuple  # ((signal, tiles), ...) in file order

    def over(self, signals: tuple) -> tuple | None:
        """(tilings, tiles per signal) for a coder of ``signals``; None if it tiles none of them."""
        tiles = dict(self.resolution)
        per_signal = [int(tiles.get(s, 1)) for s in signals]
        if not any(s in tiles for s in signals):
            return None
        return self.tilings, per_signal


@dataclass(frozen=True)
class HordeSpec:
    update_period: float
    preset: str
    signals: dict  # name -> SignalSpec
    gvfs: tuple
    arm_config: str = "bento_arm.yaml"
    evaluation: dict = field(default_factory=lambda: dict(EVALUATION_DEFAULTS))
    tilings: tuple = ()  # TilingLevel, in file order; empty: the preset's levels

    def levels(self, signals: tuple) -> list | None:
        """The tile levels of a coder of ``signals``: from ``tilings`` (those that name one of them), or
        None for the preset's."""
        if not self.tilings:
            return None
        out = [lv for lv in (level.over(tuple(signals)) for level in self.tilings) if lv is not None]
        if not out:
            raise ValueError(f"no level of tilings names any of the signals {', '.join(signals)}")
        return [{"tilings": n, "resolution": r} for n, r in out]

    def topics(self) -> dict:
        """topic -> kind of every topic the signals read."""
        return {s.topic: s.kind for s in self.signals.values()}

    def without(self, signal: str, suffix: str | None = None) -> HordeSpec:
        """This Horde plus a copy, named ``<name>/no_<signal>``, of every GVF that uses ``signal``."""
        if signal not in self.signals:
            raise KeyError(f"no signal {signal!r}; known: {', '.join(self.signals)}")
        suffix = suffix or f"/no_{signal}"
        extra = [
            replace(g, name=g.name + suffix, signals=tuple(s for s in g.signals if s != signal))
            for g in self.gvfs
            if signal in g.signals and len(g.signals) > 1
        ]
        return replace(self, gvfs=(*self.gvfs, *extra))


def parse_horde_spec(
    data: Mapping[str, Any], source: str | None = None, joint_limits: Mapping[str, tuple] | None = None
) -> HordeSpec:
    """A checked :class:`HordeSpec`; ``range: null`` signals take ``joint_limits[joint]``."""
    check(data, SCHEMA, RULES, source=source, what="GVF configuration")
    period = float(data["update_period"])
    signals = {}
    for name, s in data["signals"].items():
        rng = s.get("range")
        if rng is None:
            if joint_limits is None or s["joint"] not in joint_limits:
                raise ValueError(
                    f"{source or 'GVF configuration'}: signals.{name}: range null needs the limits "
                    f"of joint {s['joint']!r}"
                )
            rng = joint_limits[s["joint"]]
        signals[name] = SignalSpec(
            name,
            s["kind"],
            s["topic"],
            s.get("joint", ""),
            s.get("field", "position"),
            tuple(int(c) for c in s.get("channels", ())),
            float(s.get("tau", 0.0)),
            (float(rng[0]), float(rng[1])),
        )
    gvfs = []
    for g in data["gvfs"]:
        gamma = float(g["gamma"]) if "gamma" in g else 1.0 - period / float(g["timescale"])
        if not 0.0 <= gamma < 1.0:
            raise ValueError(
                f"{source or 'GVF configuration'}: gvf {g['name']!r}: timescale {g['timescale']} s "
                f"is shorter than the update period {period} s"
            )
        gvfs.append(
            GvfSpec(
                g["name"],
                g["cumulant"],
                gamma,
                float(g["lambda"]),
                float(g["alpha"]),
                tuple(g["signals"]),
                bool(g.get("true_online", False)),
            )
        )
    evaluation = {**EVALUATION_DEFAULTS, **(data.get("evaluation") or {})}
    tilings = tuple(
        TilingLevel(int(level["tilings"]), tuple((str(k), int(v)) for k, v in level["resolution"].items()))
        for level in data.get("tilings") or ()
    )
    return HordeSpec(
        period,
        data["preset"],
        signals,
        tuple(gvfs),
        data.get("arm_config", "bento_arm.yaml"),
        evaluation,
        tilings,
    )


def load_horde_spec(path: str | os.PathLike, joint_limits: Mapping[str, tuple] | None = None) -> HordeSpec:
    """The GVF file at ``path``; ``range: null`` takes ``joint_limits`` or the arm file's limits."""
    data = read_yaml_mapping(path, "GVF configuration")
    if joint_limits is None and any(
        isinstance(s, dict) and s.get("range", 0) is None for s in (data.get("signals") or {}).values()
    ):
        from acrl_lfd.arm import arm_joint_limits

        joints = [s.get("joint") for s in data["signals"].values() if isinstance(s, dict) and s.get("joint")]
        joint_limits = arm_joint_limits(str(data.get("arm_config", "bento_arm.yaml")), sorted(set(joints)))
    return parse_horde_spec(data, str(path), joint_limits)
