"""Learning each object's HSV range from a few labelled frames, and checking the result on them.

Every labelled frame shows one object (or "none") on the task's plain background. The object's pixels
are those far in colour from the background, which is read from each frame's border; frames labelled
"none" show what the background alone gives each range. Of the object's pixels, those near its dominant
hue (the hue histogram's peak, weighted by saturation) are its colour; shadows, highlights and printed
features such as a smiley's eyes fall away. The range is the central ``coverage`` of their hue,
saturation and value, widened by a margin; the pixel threshold sits between the fraction the range
covers in the object's own frames and the most it covers in any other frame (geometric midpoint), so the
decision is as far from both as it can be.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from acrl_lfd.vision.config import NONE, ObjectRange, VisionConfig
from acrl_lfd.vision.image import downscale, to_hsv
from acrl_lfd.vision.objects import ObjectDetector

#: Default RGB colours of the debug masks, in object order.
_DISPLAY = [(0, 90, 255), (255, 40, 40), (255, 230, 0), (0, 220, 90), (220, 0, 220), (0, 220, 220)]


@dataclass
class CalibrationOptions:
    coverage: float = 0.96          # central share of the object's pixels the range spans, per channel
    hue_margin: float = 8.0         # degrees added on each side of the hue range
    sv_margin: float = 0.08         # added below the saturation and value ranges (fractions)
    foreground_distance: float = 60.0  # BGR distance from the background that makes a pixel foreground
    hue_window: float = 30.0        # degrees either side of the dominant hue kept as the object's colour
    downscale: int = 2              # the processing downscale written to the file (and used here)


@dataclass
class CalibrationReport:
    """How the learned ranges do on the frames they were learned from."""

    frames: int
    correct: int
    confusion: dict = field(default_factory=dict)  # (label, decided) -> count
    separation: dict = field(default_factory=dict)  # object -> (min own fraction, max other fraction)

    def lines(self) -> list:
        out = [f"{self.correct}/{self.frames} calibration frames classified as labelled"]
        for name, (own, other) in self.separation.items():
            verdict = "separated" if own > other else "OVERLAPS another label"
            out.append(f"  {name}: own frames >= {own:.4f} of pixels, other frames <= {other:.4f} "
                       f"({verdict})")
        for (label, decided), count in sorted(self.confusion.items()):
            if label != decided:
                out.append(f"  {count} frame(s) labelled {label} decided as {decided}")
        return out


def _hue_degrees(hsv: np.ndarray) -> np.ndarray:
    return hsv[..., 0].astype(np.float64) * 2.0


def _dominant_hue(hue: np.ndarray, weight: np.ndarray) -> float:
    hist, edges = np.histogram(hue, bins=72, range=(0.0, 360.0), weights=weight)
    # A circular smoothing so that a peak split across 0/360 is still one peak.
    smooth = hist + 0.5 * (np.roll(hist, 1) + np.roll(hist, -1))
    k = int(np.argmax(smooth))
    return float((edges[k] + edges[k + 1]) / 2.0)


def _circular_offset(hue: np.ndarray, centre: float) -> np.ndarray:
    """Signed hue difference from ``centre`` in (-180, 180]."""
    return (hue - centre + 180.0) % 360.0 - 180.0


def _border_colour(frame: np.ndarray) -> np.ndarray:
    """The frame's background colour: the median of its border pixels (the object is nearer the middle).

    Read per frame, so that a change of illumination between frames is not taken for an object.
    """
    border = np.concatenate([frame[0], frame[-1], frame[:, 0], frame[:, -1]])
    return np.median(border, axis=0)


def _object_order(pairs: list[tuple], names: Sequence[str] | None) -> list[str]:
    """The objects' order (``names``, or the labels as they first appear), checked against the labels."""
    order = list(names) if names else []
    for label, _ in pairs:
        if not names and label != NONE and label not in order:
            order.append(label)
    unknown = sorted({label for label, _ in pairs if label != NONE and label not in order})
    if unknown:
        raise ValueError(f"frames labelled with objects not in the list: {', '.join(unknown)}")
    if not order:
        raise ValueError("every frame is labelled 'none': there is no object to learn")
    missing = [n for n in order if not any(label == n for label, _ in pairs)]
    if missing:
        raise ValueError(f"no labelled frame shows {', '.join(missing)}")
    return order


def _colour_range(name: str, index: int, pairs: list[tuple], backgrounds: list[np.ndarray],
                  opts: CalibrationOptions) -> ObjectRange:
    """The hue, saturation and value range of the pixels that differ from the background in the frames
    labelled ``name`` (its id ``index + 1``; the threshold is set afterwards)."""
    hues, sats, vals = [], [], []
    for (label, frame), bg in zip(pairs, backgrounds):
        if label != name:
            continue
        distance = np.linalg.norm(frame.astype(np.float64) - bg, axis=2)
        hsv = to_hsv(frame)[distance > opts.foreground_distance]
        hues.append(hsv[:, 0].astype(np.float64) * 2.0)
        sats.append(hsv[:, 1] / 255.0)
        vals.append(hsv[:, 2] / 255.0)
    hue, sat, val = (np.concatenate(x) for x in (hues, sats, vals))
    if hue.size == 0:
        raise ValueError(f"no pixel of the frames labelled {name} differs from the background")
    centre = _dominant_hue(hue, sat)
    offset = _circular_offset(hue, centre)
    keep = np.abs(offset) <= opts.hue_window
    if not np.any(keep):
        raise ValueError(f"the pixels of {name} have no dominant hue")
    tail = (1.0 - opts.coverage) / 2.0 * 100.0
    lo_off, hi_off = np.percentile(offset[keep], [tail, 100.0 - tail])
    s_lo = float(np.percentile(sat[keep], tail))
    v_lo = float(np.percentile(val[keep], tail))
    h_lo = (centre + lo_off - opts.hue_margin) % 360.0
    h_hi = (centre + hi_off + opts.hue_margin) % 360.0
    return ObjectRange(
        name=name, id=index + 1, hue=(round(h_lo, 1), round(h_hi, 1)),
        saturation=(round(max(0.0, s_lo - opts.sv_margin), 3), 1.0),
        value=(round(max(0.0, v_lo - opts.sv_margin), 3), 1.0),
        min_fraction=1.0, display=_DISPLAY[index % len(_DISPLAY)])


def calibrate(
    labelled: Iterable[tuple], names: Sequence[str] | None = None, options: CalibrationOptions | None = None
) -> tuple:
    """Learn a :class:`VisionConfig` from ``(label, bgr_frame)`` pairs; returns (config, report).

    ``names`` fixes the objects' order (their signal values are 1, 2, ...); by default the order in which
    labels first appear. Frames labelled "none" show the background only.
    """
    opts = options or CalibrationOptions()
    pairs = [(str(label), downscale(np.ascontiguousarray(frame), opts.downscale))
             for label, frame in labelled]
    if not pairs:
        raise ValueError("no labelled frames to calibrate from")
    order = _object_order(pairs, names)
    backgrounds = [_border_colour(f) for _, f in pairs]
    ranges = [_colour_range(name, index, pairs, backgrounds, opts) for index, name in enumerate(order)]

    # Thresholds: between the object's worst own frame and the best any other frame gives its range.
    probe = ObjectDetector(VisionConfig(tuple(ranges), downscale=1))
    fractions = [(label, probe.detect(frame, "bgr8").fractions) for label, frame in pairs]
    separation, thresholds = {}, []
    for index, obj in enumerate(ranges):
        own = min(f[index] for label, f in fractions if label == obj.name)
        others = [f[index] for label, f in fractions if label != obj.name]
        other = max(others) if others else 0.0
        separation[obj.name] = (float(own), float(other))
        low = max(other, own * 0.1, 1e-5)
        thresholds.append(float(np.sqrt(low * own)) if own > low else float(own))
    objects = tuple(
        ObjectRange(o.name, o.id, o.hue, o.saturation, o.value, round(max(t, 1e-5), 5), o.display)
        for o, t in zip(ranges, thresholds)
    )
    config = VisionConfig(objects, downscale=opts.downscale, skip=0)
    detector = ObjectDetector(VisionConfig(objects, downscale=1))
    confusion: dict = {}
    correct = 0
    for label, frame in pairs:
        decided = detector.detect(frame, "bgr8").object
        confusion[(label, decided)] = confusion.get((label, decided), 0) + 1
        correct += decided == label
    return config, CalibrationReport(len(pairs), correct, confusion, separation)
