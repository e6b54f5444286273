"""Counting each object's pixels in a frame and deciding which object, if any, is in view."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from acrl_lfd.vision.config import NONE, NONE_ID, ObjectRange, VisionConfig
from acrl_lfd.vision.image import downscale, to_bgr, to_hsv


@dataclass
class Detection:
    """What one frame showed: the decided object ("none" if no object had enough pixels) and the counts."""

    object: str
    id: int
    names: list
    fractions: np.ndarray  # per object, of the (downscaled) frame's pixels
    masks: list | None = None  # per object, uint8 0/255 of the downscaled frame, when asked for
    frame: np.ndarray | None = None  # the downscaled BGR frame, when masks are asked for


def object_mask(hsv: np.ndarray, obj: ObjectRange) -> np.ndarray:
    """0/255 mask of the pixels of an 8-bit HSV frame inside ``obj``'s range."""
    bounds = obj.opencv_bounds()
    mask = cv2.inRange(hsv, bounds[0][0], bounds[0][1])
    for lower, upper in bounds[1:]:
        mask = cv2.bitwise_or(mask, cv2.inRange(hsv, lower, upper))
    return mask


def decide(config: VisionConfig, fractions: np.ndarray) -> tuple:
    """(name, id) of the object with the largest pixel fraction among those over their threshold."""
    best, best_fraction = None, -1.0
    for obj, fraction in zip(config.objects, fractions):
        if fraction >= obj.min_fraction and fraction > best_fraction:
            best, best_fraction = obj, float(fraction)
    return (NONE, NONE_ID) if best is None else (best.name, best.id)


class ObjectDetector:
    """The thesis's colour segmentation: HSV conversion, per-object pixel fractions, one decision."""

    def __init__(self, config: VisionConfig, downscale_factor: int | None = None) -> None:
        self.config = config
        self.downscale = int(config.downscale if downscale_factor is None else downscale_factor)
        if self.downscale < 1:
            raise ValueError(f"downscale must be >= 1, got {self.downscale}")

    def detect(self, frame: np.ndarray, encoding: str, keep_masks: bool = False) -> Detection:
        """Classify one frame (height x width [x channels] uint8 in ``encoding``)."""
        bgr = downscale(to_bgr(frame, encoding), self.downscale)
        hsv = to_hsv(bgr)
        pixels = float(hsv.shape[0] * hsv.shape[1])
        masks = [object_mask(hsv, obj) for obj in self.config.objects]
        fractions = np.array([cv2.countNonZero(m) / pixels for m in masks])
        name, ident = decide(self.config, fractions)
        return Detection(name, ident, self.config.names, fractions,
                         masks if keep_masks else None, bgr if keep_masks else None)


class FrameSkipper:
    """Lets one frame in every ``skip + 1`` through, so a slow consumer keeps pace with a fast camera."""

    def __init__(self, skip: int) -> None:
        if skip < 0:
            raise ValueError(f"skip must be >= 0, got {skip}")
        self.skip = int(skip)
        self._count = 0

    def __call__(self) -> bool:
        """True when this frame is to be processed."""
        take = self._count == 0
        self._count = (self._count + 1) % (self.skip + 1)
        return take
