"""What a bento_cyberglove mapping preset (``config/bento_cyberglove.yaml``) must hold.

Checked with ``bento_common.validation``: the schema says structure, types and ranges; the rules what
relates keys (``min`` below ``max``, a joint driven twice, weights that sum to zero).
"""

from __future__ import annotations

import math
from typing import Any, Iterator, Mapping

from bento_common.validation import Problem, check

WHAT = "bento_cyberglove configuration"

_POSITIVE = {"type": "number", "exclusiveMinimum": 0}

GLOVE_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": ["channels"],
    "additionalProperties": False,
    "properties": {
        "glove_topic": {"type": "string", "minLength": 1},
        "rate": {**_POSITIVE, "message": "must be > 0 Hz, got {value!r}"},
        "stale_timeout": {**_POSITIVE, "message": "must be > 0 s, got {value!r}"},
        "channels": {
            "type": "array", "minItems": 1, "message": "at least one glove channel is needed",
            "items": {
                "type": "object",
                "required": ["joint", "glove", "scale", "offset", "min", "max", "max_rate"],
                "additionalProperties": False,
                "properties": {
                    "joint": {"type": "string", "minLength": 1},
                    "glove": {
                        "anyOf": [
                            {"type": "string", "pattern": "^G_"},
                            {"type": "object", "minProperties": 1,
                             "propertyNames": {"pattern": "^G_"},
                             "additionalProperties": {"type": "number", "minimum": 0}},
                        ],
                        "message": "must be a G_* glove joint or a mapping of G_* joints to weights >= 0, "
                                   "got {value!r}",
                    },
                    "scale": {"type": "number"},
                    "offset": {"type": "number"},
                    "min": {"type": "number"},
                    "max": {"type": "number"},
                    "max_rate": {**_POSITIVE, "message": "must be > 0 rad/s, got {value!r}"},
                },
            },
        },
    },
}


def _real(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _channel_rules(data: Any) -> Iterator[Problem]:
    channels = data.get("channels") if isinstance(data, Mapping) else None
    if not isinstance(channels, list):
        return
    driven: dict[str, int] = {}
    for index, channel in enumerate(channels):
        if not isinstance(channel, Mapping):
            continue
        low, high = channel.get("min"), channel.get("max")
        if _real(low) and _real(high) and not high > low:
            yield Problem(("channels", index, "max"), f"{high!r} must be greater than min {low!r}")
        glove = channel.get("glove")
        if isinstance(glove, Mapping) and all(_real(w) for w in glove.values()) and sum(glove.values()) <= 0:
            yield Problem(("channels", index, "glove"), "the weights must not all be 0")
        joint = channel.get("joint")
        if isinstance(joint, str):
            if joint in driven:
                yield Problem(("channels", index, "joint"), f"joint {joint!r} is driven by more than one "
                                                            f"channel (also channels[{driven[joint]}])")
            else:
                driven[joint] = index


GLOVE_RULES = (_channel_rules,)


def validate_glove_mapping(config: Any, source: str | None = None) -> None:
    """Raise a ConfigError listing every problem of a bento_cyberglove preset."""
    check(config, GLOVE_SCHEMA, GLOVE_RULES, source=source, what=WHAT)
