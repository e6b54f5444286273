"""What a bento_cyberglove mapping preset (``config/bento_cyberglove.yaml``) must hold.

Checked with ``bento_common.validation``: the schema says structure, types and ranges; the rules what
relates keys (``min`` below ``max``, a joint driven twice, weights that sum to zero).
"""

from __future__ import annotations

from typing import Any, Iterator, Mapping

from bento_common.validation import NAME, NON_NEGATIVE, NUMBER, POSITIVE, Problem, check, section
from bento_teleop.config import RATE, STALE_TIMEOUT, FirstUse, entries, ordered_pair, real

WHAT = "bento_cyberglove configuration"

_GLOVE_JOINTS = {
    "anyOf": [
        {"type": "string", "pattern": "^G_"},
        {"type": "object", "minProperties": 1, "propertyNames": {"pattern": "^G_"},
         "additionalProperties": NON_NEGATIVE},
    ],
    "message": "must be a G_* glove joint or a mapping of G_* joints to weights >= 0, got {value!r}",
}

_CHANNEL = section({
    "joint": NAME,
    "glove": _GLOVE_JOINTS,
    "scale": NUMBER,
    "offset": NUMBER,
    "min": NUMBER,
    "max": NUMBER,
    "max_rate": {**POSITIVE, "message": "must be > 0 rad/s, got {value!r}"},
})

#: What dynamic_reconfigure may change of a channel, checked as the preset checks it.
_TUNING = section({key: _CHANNEL["properties"][key] for key in ("scale", "offset", "max_rate")})

GLOVE_SCHEMA: dict[str, Any] = section({
    "glove_topic": NAME,
    "rate": RATE,
    "stale_timeout": STALE_TIMEOUT,
    "channels": {"type": "array", "minItems": 1, "message": "at least one glove channel is needed",
                 "items": _CHANNEL},
}, optional=("glove_topic", "rate", "stale_timeout"), renamed={"watchdog_timeout": "stale_timeout"})


def _channel_rules(data: Any) -> Iterator[Problem]:
    driven = FirstUse()
    for index, channel in entries(data, "channels"):
        yield from ordered_pair(channel, ("channels", index), "min", "max")
        glove = channel.get("glove")
        if isinstance(glove, Mapping) and all(real(w) for w in glove.values()) and sum(glove.values()) <= 0:
            yield Problem(("channels", index, "glove"), "the weights must not all be 0")
        first = driven.again(channel.get("joint"), f"channels[{index}]")
        if first:
            yield Problem(("channels", index, "joint"),
                          f"joint {channel['joint']!r} is driven by more than one channel (also {first})")


GLOVE_RULES = (_channel_rules,)


def validate_glove_mapping(config: Any, source: str | None = None) -> None:
    """Raise a ConfigError listing every problem of a bento_cyberglove preset."""
    check(config, GLOVE_SCHEMA, GLOVE_RULES, source=source, what=WHAT)


def validate_tuning(values: Mapping[str, Any], joint: str) -> None:
    """Raise a ConfigError when retuned values of ``joint``'s channel break the preset's rules."""
    check(dict(values), _TUNING, what=f"bento_cyberglove channel {joint!r}")
