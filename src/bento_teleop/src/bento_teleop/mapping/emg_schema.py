"""What a bento_trigno mapping preset (``config/bento_trigno.yaml``) must hold.

Checked with ``bento_common.validation``: :data:`MAPPING_SCHEMA` says the structure, types and ranges;
:data:`MAPPING_RULES` what relates two keys (a group naming a channel that is not there, a joint
driven by two groups, max not above threshold). Every problem is listed at once, in file order.
"""

from __future__ import annotations

from typing import Any, Iterator, Mapping

from bento_common.validation import (
    NAME,
    NON_NEGATIVE,
    NUMBER,
    POSITIVE,
    POSITIVE_INT,
    Problem,
    check,
    section,
)
from bento_teleop.config import RATE, STALE_TIMEOUT, FirstUse, entries, ordered_pair
from bento_teleop.mapping.emg_sources import MYO, MYO_POD_IDS, MYO_PODS, SOURCE_TYPES

WHAT = "bento_trigno configuration"
FILTER_TYPES = ("exponential", "window")
COMBINE_MODES = ("mean", "max")
SENSOR_MIN, SENSOR_MAX = 1, 16  # Trigno sensor numbers

_CHANNEL_NAMES = {
    "anyOf": [{"type": "string"}, {"type": "null"}, {"type": "array", "items": {"type": "string"}}],
    "message": "must be a channel name or a list of channel names, got {value!r}",
}

FILTER_SCHEMA: dict[str, Any] = section({
    "type": {"enum": list(FILTER_TYPES)},
    "tau": {**POSITIVE, "maximum": 1, "message": "must be in (0, 1], got {value!r}"},
    "window": {**POSITIVE_INT, "message": "must be a whole number of samples >= 1, got {value!r}"},
}, optional=("type", "tau", "window"))

_SOURCE = section({
    "type": {"enum": list(SOURCE_TYPES), "message": "must be trigno or myo, got {value!r}"},
    "topic": NAME,
    "rate": {**POSITIVE, "message": "must be > 0 Hz, got {value!r}"},
}, optional=("topic", "rate"))

_CHANNEL = section({
    "name": NAME,
    "sensor": {"type": "integer", "minimum": SENSOR_MIN, "maximum": SENSOR_MAX,
               "message": f"must be a Trigno sensor number {SENSOR_MIN}-{SENSOR_MAX}, got {{value!r}}"},
    "gain": POSITIVE,
    "threshold": NON_NEGATIVE,
    "max": NUMBER,
})

_JOINT = section({
    "name": NAME,
    "scale": NUMBER,
    "bound": {**POSITIVE, "message": "must be > 0 rad/s, got {value!r}"},
})

_GROUP = section({
    "name": NAME,
    "positive": _CHANNEL_NAMES,
    "negative": _CHANNEL_NAMES,
    "combine": {"enum": list(COMBINE_MODES)},
    "joints": {"type": "array", "minItems": 1, "message": "needs at least one joint", "items": _JOINT},
}, optional=("positive", "negative", "combine"))

MAPPING_SCHEMA: dict[str, Any] = section({
    "rate": RATE,
    "stale_timeout": STALE_TIMEOUT,
    "filter": FILTER_SCHEMA,
    "source": _SOURCE,
    "channels": {"type": "array", "minItems": 1, "message": "at least one EMG channel is needed",
                 "items": _CHANNEL},
    "groups": {"type": "array", "items": _GROUP},
}, optional=("rate", "stale_timeout", "filter", "source"), renamed={"watchdog_timeout": "stale_timeout"})


def channel_names(value: Any) -> list[str]:
    """A group side as a list: one name, a list of names, or nothing."""
    if isinstance(value, str):
        return [value]
    return [v for v in value if isinstance(v, str)] if isinstance(value, list) else []


def filter_rules(spec: Any) -> Iterator[Problem]:
    if isinstance(spec, Mapping) and spec.get("type") == "window" and "window" not in spec:
        yield Problem(("window",), "missing (filter type 'window' needs it, in samples)")


def _filter_rule(data: Any) -> Iterator[Problem]:
    spec = data.get("filter") if isinstance(data, Mapping) else None
    for problem in filter_rules(spec):
        yield Problem(("filter", *problem.path), problem.message)


def _source_rule(data: Any) -> Iterator[Problem]:
    source = data.get("source") if isinstance(data, Mapping) else None
    if not (isinstance(source, Mapping) and source.get("type") == MYO):
        return
    for index, channel in entries(data, "channels"):
        sensor = channel.get("sensor")
        pod = isinstance(sensor, int) and not isinstance(sensor, bool)
        if pod and sensor not in MYO_POD_IDS:
            yield Problem(("channels", index, "sensor"),
                          f"must be a Myo pod 1-{MYO_PODS} (source myo), got {sensor!r}")


def _channel_rules(data: Any) -> Iterator[Problem]:
    names = FirstUse()
    for index, channel in entries(data, "channels"):
        yield from ordered_pair(channel, ("channels", index), "threshold", "max")
        first = names.again(channel.get("name"), f"channels[{index}]")
        if first:
            yield Problem(("channels", index, "name"),
                          f"duplicate channel name {channel['name']!r} (also {first})")


def _group_rules(data: Any) -> Iterator[Problem]:
    known = [c.get("name") for _, c in entries(data, "channels")]
    if not known:
        return  # no channels to name: the schema says so once, not once per group
    driven = FirstUse()
    for index, group in entries(data, "groups"):
        sides = {side: channel_names(group.get(side)) for side in ("positive", "negative")}
        for side, names in sides.items():
            unknown = [n for n in names if n not in known]
            if unknown:
                yield Problem(("groups", index, side), f"names unknown channels {unknown} "
                                                       f"(known: {[n for n in known if n]})")
        if not sides["positive"] and not sides["negative"]:
            yield Problem(("groups", index), "needs at least one positive or negative channel")
        for k, joint in entries(group, "joints"):
            first = driven.again(joint.get("name"), f"groups[{index}]")
            if first:
                yield Problem(("groups", index, "joints", k, "name"),
                              f"joint {joint['name']!r} is driven by more than one group (also {first})")


MAPPING_RULES = (_filter_rule, _source_rule, _channel_rules, _group_rules)


def validate_mapping(config: Any, source: str | None = None) -> None:
    """Raise a ConfigError listing every problem of a mapping preset."""
    check(config, MAPPING_SCHEMA, MAPPING_RULES, source=source, what=WHAT)


def _pair_rule(channel: Any) -> Iterator[Problem]:
    if isinstance(channel, Mapping):
        yield from ordered_pair(channel, (), "threshold", "max")


def validate_channel(channel: Any) -> None:
    """Raise a ConfigError listing every problem of one channel (a retuned one)."""
    name = channel.get("name") if isinstance(channel, Mapping) else None
    check(channel, _CHANNEL, (_pair_rule,), what=f"bento_trigno channel {name!r}")


def validate_filter(spec: Any) -> None:
    check(spec, FILTER_SCHEMA, (filter_rules,), what="EMG filter")
