"""The objects the camera looks for: each one's HSV colour range, its signal value and when it counts.

A vision file (``config/vision.yaml``, or one written by the calibration) lists the objects in order::

    objects:
      - name: blue_ball
        id: 1                      # the object signal the GVFs see; 0 is "none"
        hue: [200.0, 250.0]        # degrees in [0, 360]; min above max wraps through 0 (reds)
        saturation: [0.45, 1.0]    # fractions in [0, 1]
        value: [0.15, 1.0]
        min_fraction: 0.04         # of the frame's pixels, for the object to count as seen
        display: [0, 90, 255]      # RGB of its mask in the debug image
    processing:
      downscale: 2                 # shrink frames this many times before counting (1: full size)
      skip: 0                      # frames dropped between two processed ones

The ranges are in degrees and fractions, not OpenCV's hue/2 and 0-255, so the file reads the same
whatever library counts the pixels.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from acrl_lfd.schemas import list_entries
from bento_common.validation import FRACTION, NAME, NON_NEGATIVE_INT, Problem, check, read_yaml_mapping

NONE = "none"
NONE_ID = 0

_PAIR_01 = {"type": "array", "minItems": 2, "maxItems": 2,
            "items": FRACTION,
            "message": "{value!r} is not a [min, max] pair of fractions in 0-1"}

SCHEMA: dict = {
    "type": "object",
    "required": ["objects"],
    "additionalProperties": False,
    "properties": {
        "objects": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["name", "id", "hue", "saturation", "value", "min_fraction"],
                "additionalProperties": False,
                "properties": {
                    "name": NAME,
                    "id": {"type": "integer", "minimum": 1, "maximum": 255,
                           "message": "id {value!r} is not an integer in 1-255 (0 means none)"},
                    "hue": {"type": "array", "minItems": 2, "maxItems": 2,
                            "items": {"type": "number", "minimum": 0.0, "maximum": 360.0},
                            "message": "{value!r} is not a [min, max] pair of degrees in 0-360"},
                    "saturation": _PAIR_01,
                    "value": _PAIR_01,
                    "min_fraction": {"type": "number", "exclusiveMinimum": 0.0, "maximum": 1.0},
                    "display": {"type": "array", "minItems": 3, "maxItems": 3,
                                "items": {"type": "integer", "minimum": 0, "maximum": 255},
                                "message": "{value!r} is not an RGB triple of integers in 0-255"},
                },
            },
        },
        "processing": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "downscale": {"type": "integer", "minimum": 1, "maximum": 64},
                "skip": NON_NEGATIVE_INT,
            },
        },
    },
}


def _unique(data: Any) -> Iterator[Problem]:
    for key in ("name", "id"):
        seen: dict = {}
        for index, entry in list_entries(data, "objects"):
            value = entry.get(key)
            if isinstance(value, (str, int)) and value in seen:
                yield Problem(("objects", index, key),
                              f"{key} {value!r} is used twice (also objects[{seen[value]}])")
            seen.setdefault(value, index)


def _not_none(data: Any) -> Iterator[Problem]:
    for index, entry in list_entries(data, "objects"):
        if entry.get("name") == NONE:
            yield Problem(("objects", index, "name"), f"{NONE!r} is the name of seeing no object")


def _ordered(data: Any) -> Iterator[Problem]:
    for index, entry in list_entries(data, "objects"):
        for key in ("saturation", "value"):
            pair = entry.get(key)
            if isinstance(pair, list) and len(pair) == 2 and all(isinstance(v, (int, float)) for v in pair) \
                    and pair[0] > pair[1]:
                yield Problem(("objects", index, key), f"min {pair[0]} is above max {pair[1]}")


RULES = (_unique, _not_none, _ordered)


@dataclass(frozen=True)
class ObjectRange:
    """One object's colour range (degrees and fractions), its signal value and its pixel threshold."""

    name: str
    id: int
    hue: tuple
    saturation: tuple
    value: tuple
    min_fraction: float
    display: tuple = (255, 255, 255)

    @property
    def wraps(self) -> bool:
        """True when the hue range runs through 0 degrees (min above max), as reds do."""
        return self.hue[0] > self.hue[1]

    def opencv_bounds(self) -> list:
        """(lower, upper) uint8 HSV bounds for ``cv2.inRange``: one pair, or two for a wrapping hue."""
        s = [round(x * 255.0) for x in self.saturation]
        v = [round(x * 255.0) for x in self.value]
        h_lo, h_hi = (int(np.floor(self.hue[0] / 2.0)), int(np.ceil(self.hue[1] / 2.0)))
        h_hi = min(h_hi, 179)
        if not self.wraps:
            return [(np.array([h_lo, s[0], v[0]], np.uint8), np.array([h_hi, s[1], v[1]], np.uint8))]
        return [(np.array([min(h_lo, 179), s[0], v[0]], np.uint8), np.array([179, s[1], v[1]], np.uint8)),
                (np.array([0, s[0], v[0]], np.uint8), np.array([h_hi, s[1], v[1]], np.uint8))]

    def to_dict(self) -> dict:
        """The YAML form of this object."""
        return {"name": self.name, "id": self.id, "hue": [float(h) for h in self.hue],
                "saturation": [float(s) for s in self.saturation], "value": [float(v) for v in self.value],
                "min_fraction": float(self.min_fraction), "display": [int(c) for c in self.display]}


@dataclass(frozen=True)
class VisionConfig:
    """The objects in signal order, and how frames are thinned before counting."""

    objects: tuple
    downscale: int = 1
    skip: int = 0

    @property
    def names(self) -> list:
        return [o.name for o in self.objects]

    def id_of(self, name: str) -> int:
        """The signal value of ``name`` (0 for "none")."""
        if name == NONE:
            return NONE_ID
        for obj in self.objects:
            if obj.name == name:
                return obj.id
        raise KeyError(f"no object {name!r}; known: {', '.join(self.names)}")

    def to_dict(self) -> dict:
        """The YAML form of this configuration (what :func:`save_vision_config` writes)."""
        return {"objects": [o.to_dict() for o in self.objects],
                "processing": {"downscale": int(self.downscale), "skip": int(self.skip)}}


def parse_vision_config(data: Mapping[str, Any], source: str | None = None) -> VisionConfig:
    """A checked :class:`VisionConfig` from a vision file's mapping; every problem is reported at once."""
    check(data, SCHEMA, RULES, source=source, what="vision configuration")
    objects = tuple(
        ObjectRange(name=o["name"], id=int(o["id"]), hue=tuple(float(h) for h in o["hue"]),
                    saturation=tuple(float(s) for s in o["saturation"]),
                    value=tuple(float(v) for v in o["value"]), min_fraction=float(o["min_fraction"]),
                    display=tuple(int(c) for c in o.get("display", (255, 255, 255))))
        for o in data["objects"]
    )
    processing = data.get("processing") or {}
    return VisionConfig(objects, int(processing.get("downscale", 1)), int(processing.get("skip", 0)))


def load_vision_config(path: str | os.PathLike) -> VisionConfig:
    """The vision file at ``path``, checked."""
    return parse_vision_config(read_yaml_mapping(path, "vision configuration"), str(path))


def save_vision_config(config: VisionConfig, path: str | os.PathLike, comment: Sequence[str] = ()) -> None:
    """Write ``config`` as YAML, with ``comment`` lines at the top."""
    import yaml

    text = "".join(f"# {line}\n" for line in comment)
    text += yaml.safe_dump(config.to_dict(), sort_keys=False, default_flow_style=None)
    tmp = f"{path}.tmp"
    with open(tmp, "w") as out:
        out.write(text)
    os.replace(tmp, path)
