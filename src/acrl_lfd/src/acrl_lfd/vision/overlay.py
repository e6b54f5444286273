"""The debug image: the frame dimmed, each object's mask painted in its display colour."""

from __future__ import annotations

import numpy as np

from acrl_lfd.vision.config import VisionConfig
from acrl_lfd.vision.objects import Detection


def mask_overlay(detection: Detection, config: VisionConfig, dim: float = 0.4) -> np.ndarray:
    """A BGR image of the detection's (downscaled) frame, dimmed, with the object masks in colour."""
    if detection.masks is None or detection.frame is None:
        raise ValueError("the detection carries no masks: detect with keep_masks=True")
    out = (detection.frame.astype(np.float32) * dim).astype(np.uint8)
    for obj, mask in zip(config.objects, detection.masks):
        r, g, b = obj.display
        out[mask > 0] = (b, g, r)
    return out
