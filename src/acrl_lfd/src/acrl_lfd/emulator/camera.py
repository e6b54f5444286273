"""Rendered camera frames of the Chapter 5 objects on a plain background: the camera's stand-in.

Each frame shows at most one object, drawn from its RGB colour with shading, noise and a per-frame
illumination gain, at a size that grows with the approach (0: far, 1: in the hand). The renderer shares
nothing with :mod:`acrl_lfd.vision` (it knows RGB colours, not HSV ranges), so the vision tests check the
segmentation against frames it did not make itself.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Mapping

import cv2
import numpy as np

from bento_common.validation import FRACTION, NON_NEGATIVE, NON_NEGATIVE_INT, check, read_yaml_mapping

SHAPES = ("ball", "sponge", "smiley")

_RGB = {"type": "array", "minItems": 3, "maxItems": 3,
        "items": {"type": "integer", "minimum": 0, "maximum": 255}}
_PAIR = {"type": "array", "minItems": 2, "maxItems": 2, "items": {"type": "number"}}
SCHEMA: dict = {
    "type": "object",
    "required": ["frame", "approach", "objects"],
    "additionalProperties": False,
    "properties": {
        "frame": {
            "type": "object",
            "required": ["width", "height", "background", "noise", "gain", "jitter"],
            "additionalProperties": False,
            "properties": {
                "width": {"type": "integer", "minimum": 8, "maximum": 4096},
                "height": {"type": "integer", "minimum": 8, "maximum": 4096},
                "background": _RGB,
                "vignette": FRACTION,
                "noise": NON_NEGATIVE,
                "gain": _PAIR,
                "jitter": {"type": "number", "minimum": 0.0, "maximum": 0.5},
            },
        },
        "approach": {
            "type": "object",
            "required": ["scale", "centre_y"],
            "additionalProperties": False,
            "properties": {"scale": _PAIR, "centre_y": _PAIR},
        },
        "objects": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": {
                "type": "object",
                "required": ["shape", "colour", "size"],
                "additionalProperties": False,
                "properties": {
                    "shape": {"enum": list(SHAPES)},
                    "colour": _RGB,
                    "size": {"type": "number", "exclusiveMinimum": 0.0, "maximum": 0.5},
                    "pores": NON_NEGATIVE_INT,
                },
            },
        },
    },
}


def default_scene_path() -> str:
    """The package's config/camera_scene.yaml."""
    here = os.path.dirname(os.path.abspath(__file__))
    package = os.path.dirname(os.path.dirname(os.path.dirname(here)))
    return os.path.join(package, "config", "camera_scene.yaml")


@dataclass
class SceneObject:
    name: str
    shape: str
    colour: tuple
    size: float
    pores: int = 0


class CameraScene:
    """Renders RGB frames (height x width x 3, uint8) of one object, or of the empty background."""

    def __init__(
        self, config: Mapping[str, Any], width: int | None = None, height: int | None = None
    ) -> None:
        check(config, SCHEMA, source=None, what="camera scene")
        frame = config["frame"]
        self.width = int(width or frame["width"])
        self.height = int(height or frame["height"])
        self.background = np.array(frame["background"], np.float32)
        self.vignette = float(frame.get("vignette", 0.0))
        self.noise = float(frame["noise"])
        self.gain = tuple(float(g) for g in frame["gain"])
        self.jitter = float(frame["jitter"])
        self.scale = tuple(float(s) for s in config["approach"]["scale"])
        self.centre_y = tuple(float(c) for c in config["approach"]["centre_y"])
        self.objects = {
            name: SceneObject(name, o["shape"], tuple(o["colour"]), float(o["size"]), int(o.get("pores", 0)))
            for name, o in config["objects"].items()
        }
        yy, xx = np.mgrid[0:self.height, 0:self.width].astype(np.float32)
        half_w, half_h = self.width / 2, self.height / 2
        r2 = ((xx - half_w) / half_w) ** 2 + ((yy - half_h) / half_h) ** 2
        self._shade = (1.0 - self.vignette * r2 / 2.0)[..., None]

    @classmethod
    def from_file(cls, path: str | None = None, **size: Any) -> CameraScene:
        path = path or default_scene_path()
        return cls(read_yaml_mapping(path, "camera scene"), **size)

    def render(self, name: str | None, approach: float, rng: np.random.Generator) -> np.ndarray:
        """A frame showing object ``name`` (None or "none": nothing) at ``approach`` in [0, 1]."""
        img = np.empty((self.height, self.width, 3), np.float32)
        img[...] = self.background
        if name not in (None, "none"):
            if name not in self.objects:
                raise KeyError(f"the scene has no object {name!r}; known: {', '.join(self.objects)}")
            self._draw(img, self.objects[name], float(np.clip(approach, 0.0, 1.0)), rng)
        img *= self._shade * rng.uniform(*self.gain)
        if self.noise > 0:
            img += rng.normal(0.0, self.noise, img.shape).astype(np.float32)
        return np.clip(img, 0, 255).astype(np.uint8)

    def _draw(self, img: np.ndarray, obj: SceneObject, approach: float, rng: np.random.Generator) -> None:
        h, w = self.height, self.width
        scale = self.scale[0] + (self.scale[1] - self.scale[0]) * approach
        cy = (self.centre_y[0] + (self.centre_y[1] - self.centre_y[0]) * approach) * h
        cx = w / 2.0
        cx += rng.uniform(-1, 1) * self.jitter * w
        cy += rng.uniform(-1, 1) * self.jitter * h
        size = obj.size * h * scale
        colour = np.array(obj.colour, np.float32)
        if obj.shape == "sponge":
            half_w, half_h = 1.6 * size, size
            x0, x1 = int(cx - half_w), int(cx + half_w)
            y0, y1 = int(cy - half_h), int(cy + half_h)
            img[max(y0, 0):max(y1, 0), max(x0, 0):max(x1, 0)] = colour
            pores = rng.uniform(0, 1, (obj.pores, 3))
            for px, py, pr in pores:
                centre = (int(x0 + px * (x1 - x0)), int(y0 + py * (y1 - y0)))
                cv2.circle(img, centre, max(1, int(size * (0.03 + 0.05 * pr))), (colour * 0.6).tolist(), -1)
            return
        yy, xx = np.ogrid[0:h, 0:w]
        d2 = ((xx - cx) ** 2 + (yy - cy) ** 2) / (size * size)
        inside = d2 <= 1.0
        # A ball lit from the upper left: brighter there, darker at the rim.
        light = 1.15 - 0.45 * np.sqrt(np.clip(((xx - cx + 0.3 * size) ** 2 + (yy - cy + 0.3 * size) ** 2)
                                              / (size * size), 0.0, 1.0))
        img[inside] = (colour[None, :] * light[inside][:, None]).clip(0, 255)
        if obj.shape == "smiley":
            dark = (20.0, 20.0, 20.0)
            eye = max(1, int(0.12 * size))
            cv2.circle(img, (int(cx - 0.35 * size), int(cy - 0.25 * size)), eye, dark, -1)
            cv2.circle(img, (int(cx + 0.35 * size), int(cy - 0.25 * size)), eye, dark, -1)
            cv2.ellipse(img, (int(cx), int(cy + 0.1 * size)), (int(0.5 * size), int(0.4 * size)), 0, 20, 160,
                        dark, max(1, int(0.08 * size)))
