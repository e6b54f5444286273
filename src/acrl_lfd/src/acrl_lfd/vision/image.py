"""Camera frames as OpenCV arrays: the encodings a ROS camera publishes, downscaling, and HSV.

OpenCV's 8-bit HSV has hue in [0, 180) (degrees / 2) and saturation and value in [0, 255]; the colour
ranges of :mod:`acrl_lfd.vision.config` are in degrees and fractions so that a file does not depend on
that convention. A mono8 frame has no colour: every pixel's saturation is 0, so only a range that admits
grey can match it.
"""

from __future__ import annotations

import cv2
import numpy as np

#: Encodings accepted, and the OpenCV conversion of each to BGR (None: already BGR).
_TO_BGR = {
    "bgr8": None,
    "rgb8": cv2.COLOR_RGB2BGR,
    "bgra8": cv2.COLOR_BGRA2BGR,
    "rgba8": cv2.COLOR_RGBA2BGR,
    "mono8": cv2.COLOR_GRAY2BGR,
}
_CHANNELS = {"bgr8": 3, "rgb8": 3, "bgra8": 4, "rgba8": 4, "mono8": 1}
ENCODINGS = tuple(_TO_BGR)


class FrameError(ValueError):
    """A frame that cannot be processed (unknown encoding, wrong shape or type)."""


def to_bgr(frame: np.ndarray, encoding: str) -> np.ndarray:
    """``frame`` (height x width [x channels], uint8) in ``encoding`` as a contiguous BGR array."""
    if encoding not in _TO_BGR:
        raise FrameError(f"unsupported image encoding {encoding!r}; supported: {', '.join(ENCODINGS)}")
    frame = np.asarray(frame)
    if frame.dtype != np.uint8:
        raise FrameError(f"{encoding} frames must be uint8, got {frame.dtype}")
    channels = 1 if frame.ndim == 2 else (frame.shape[2] if frame.ndim == 3 else -1)
    if channels != _CHANNELS[encoding] or frame.shape[0] == 0 or frame.shape[1] == 0:
        raise FrameError(f"a {encoding} frame must be height x width x {_CHANNELS[encoding]}, "
                         f"got shape {frame.shape}")
    conversion = _TO_BGR[encoding]
    if conversion is None:
        return np.ascontiguousarray(frame)
    return cv2.cvtColor(np.ascontiguousarray(frame), conversion)


def downscale(bgr: np.ndarray, factor: int) -> np.ndarray:
    """``bgr`` shrunk ``factor`` times in each direction by pixel-area averaging (1: unchanged)."""
    if factor < 1:
        raise ValueError(f"the downscale factor must be a whole number >= 1, got {factor}")
    if factor == 1:
        return bgr
    height, width = bgr.shape[:2]
    size = (max(1, width // factor), max(1, height // factor))
    return cv2.resize(bgr, size, interpolation=cv2.INTER_AREA)


def to_hsv(bgr: np.ndarray) -> np.ndarray:
    """OpenCV's 8-bit HSV of a BGR frame: hue in [0, 180), saturation and value in [0, 255]."""
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)
