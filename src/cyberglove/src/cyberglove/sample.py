"""One calibrated glove sample, as the glove feed, the bridge and the ROS node pass it along."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

#: Glove conditions, as the bridge's status records carry them (docs/cyberglove.md).
GLOVE_OK, SAMPLE_ERROR, UNPLUGGED, NO_GLOVE, BAD_CALIBRATION = 0, 1, 2, 3, 4
CONDITION_NAMES = {GLOVE_OK: "ok", SAMPLE_ERROR: "sample error", UNPLUGGED: "glove unplugged",
                   NO_GLOVE: "no glove (port missing or silent)",
                   BAD_CALIBRATION: "the calibration does not fit the glove"}


@dataclass(frozen=True)
class GloveSample:
    index: int  # glove samples counted by the reader since its start
    time: float  # [s] monotonic clock of the reading side when the record arrived
    raw: Sequence[float]  # normalised readings 0..1, in the glove's joint order
    angles: Sequence[float]  # calibrated [rad]
    out_of_range: int = 0  # readings outside the calibrated range (held at its end)
    status: int | None = None  # the glove's status byte, when it sends one
