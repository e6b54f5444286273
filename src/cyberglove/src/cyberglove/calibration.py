"""Glove calibration: normalised sensor readings (0..1) to joint angles in radians.

Two forms are read:

- the sr_cyberglove XML ``.cal`` file: per joint, points ``raw_value`` (normalised reading) to
  ``calibrated_value`` (degrees), interpolated piecewise-linearly. A reading outside the first and
  last point is held at the end point's angle and counted as out of range; sr_cyberglove's own
  lookup table reads one entry past its end there, which this form does not reproduce.
- a JSON gain/offset file (``{"id": ..., "units": "deg"|"rad", "joints": {name: {"gain", "offset"}}}``):
  ``angle = gain * raw + offset``, for calibrations made by fitting a line per sensor.

Standard library only: the bridge server that loads these runs on a lab laptop with Python and pyserial.
"""

from __future__ import annotations

import bisect
import hashlib
import json
import math
import os
import xml.etree.ElementTree as ET
from typing import Sequence


class CalibrationError(ValueError):
    """A calibration file that cannot be used; the message names the file and every problem."""

    def __init__(self, source: str, problems: Sequence[str]) -> None:
        self.problems = list(problems)
        super().__init__(f"invalid glove calibration {source}:\n  " + "\n  ".join(self.problems))


class PiecewiseLinear:
    """Interpolation between points sorted by raw value, held at the end points outside them."""

    def __init__(self, points: Sequence[tuple[float, float]]) -> None:
        self.raw = [p[0] for p in points]
        self.angle = [p[1] for p in points]

    def __call__(self, raw: float) -> tuple[float, bool]:
        """(angle, in range) for one reading."""
        if raw <= self.raw[0]:
            return self.angle[0], raw >= self.raw[0]
        if raw >= self.raw[-1]:
            return self.angle[-1], raw <= self.raw[-1]
        i = bisect.bisect_right(self.raw, raw)
        x0, x1, y0, y1 = self.raw[i - 1], self.raw[i], self.angle[i - 1], self.angle[i]
        return y0 + (y1 - y0) * (raw - x0) / (x1 - x0), True


class Linear:
    def __init__(self, gain: float, offset: float) -> None:
        self.gain, self.offset = gain, offset

    def __call__(self, raw: float) -> tuple[float, bool]:
        return self.gain * raw + self.offset, 0.0 <= raw <= 1.0


class Calibration:
    """Per-joint maps for the glove's joints, in the glove's order, and an id naming the file's content."""

    def __init__(self, calibration_id: str, maps: dict[str, object]) -> None:
        self.id = calibration_id
        self.maps = maps

    def for_joints(self, names: Sequence[str]) -> JointCalibration:
        missing = [n for n in names if n not in self.maps]
        if missing:
            raise CalibrationError(self.id, [f"no calibration for {n}" for n in missing])
        return JointCalibration(self.id, [self.maps[n] for n in names])


class JointCalibration:
    """A Calibration bound to one glove's joint order."""

    def __init__(self, calibration_id: str, maps: list[object]) -> None:
        self.id = calibration_id
        self._maps = maps

    def apply(self, raw: Sequence[float]) -> tuple[list[float], int]:
        """(angles [rad], how many readings were outside the calibrated range)."""
        if len(raw) != len(self._maps):
            raise ValueError(f"calibration has {len(self._maps)} joints, the sample {len(raw)}")
        angles, outside = [], 0
        for fn, value in zip(self._maps, raw):
            angle, inside = fn(value)  # type: ignore[operator]
            angles.append(angle)
            outside += not inside
        return angles, outside


def load_calibration(path: str) -> Calibration:
    """The calibration in ``path``: ``.cal``/``.xml`` is the sr_cyberglove form, ``.json`` gain/offset."""
    try:
        with open(path, "rb") as stream:
            content = stream.read()
    except OSError as error:
        raise CalibrationError(path, [f"cannot read it: {error.strerror}"]) from error
    calibration_id = f"{os.path.basename(path)}@{hashlib.sha256(content).hexdigest()[:12]}"
    if path.lower().endswith(".json"):
        maps = _gain_offset(path, content)
    elif path.lower().endswith((".cal", ".xml")):
        maps = _sr_xml(path, content)
    else:
        raise CalibrationError(path, ["the file name must end in .cal or .xml (sr_cyberglove) or .json"])
    return Calibration(calibration_id, maps)


def _number(text: object, where: str, problems: list[str]) -> float:
    try:
        value = float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        problems.append(f"{where}: {text!r} is not a number")
        return math.nan
    if not math.isfinite(value):
        problems.append(f"{where}: must be a finite number, got {text!r}")
    return value


def _sr_xml(path: str, content: bytes) -> dict[str, object]:
    try:
        root = ET.fromstring(content)
    except ET.ParseError as error:
        raise CalibrationError(path, [f"not valid XML: {error}"]) from error
    problems: list[str] = []
    maps: dict[str, object] = {}
    for index, joint in enumerate(root.iter("Joint")):
        name = joint.get("name")
        if not name:
            problems.append(f"Joint[{index}]: has no name")
            continue
        if name in maps:
            problems.append(f"Joint {name}: appears twice")
        points = []
        for k, point in enumerate(joint.iter("calib")):
            raw = _number(point.get("raw_value"), f"Joint {name} calib[{k}].raw_value", problems)
            deg = _number(point.get("calibrated_value"), f"Joint {name} calib[{k}].calibrated_value",
                          problems)
            points.append((raw, math.radians(deg)))
        points.sort()
        raws = [p[0] for p in points]
        if len(points) < 2:
            problems.append(f"Joint {name}: needs at least 2 calib points, has {len(points)}")
        elif any(b <= a for a, b in zip(raws, raws[1:])):
            problems.append(f"Joint {name}: two calib points have the same raw_value")
        maps[name] = PiecewiseLinear(points)
    if not maps and not problems:
        problems.append("no <Joint> elements")
    if problems:
        raise CalibrationError(path, problems)
    return maps


def _gain_offset(path: str, content: bytes) -> dict[str, object]:
    try:
        data = json.loads(content.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as error:
        raise CalibrationError(path, [f"not valid JSON: {error}"]) from error
    problems: list[str] = []
    if not isinstance(data, dict) or not isinstance(data.get("joints"), dict) or not data["joints"]:
        raise CalibrationError(path, ["must be a mapping with a non-empty 'joints' mapping"])
    units = data.get("units", "deg")
    if units not in ("deg", "rad"):
        problems.append(f"units: {units!r} is not 'deg' or 'rad'")
    scale = math.pi / 180.0 if units == "deg" else 1.0
    maps: dict[str, object] = {}
    for name, entry in data["joints"].items():
        if not isinstance(entry, dict) or set(entry) != {"gain", "offset"}:
            problems.append(f"joints.{name}: must hold exactly 'gain' and 'offset'")
            continue
        gain = _number(entry["gain"], f"joints.{name}.gain", problems)
        offset = _number(entry["offset"], f"joints.{name}.offset", problems)
        maps[name] = Linear(gain * scale, offset * scale)
    if problems:
        raise CalibrationError(path, problems)
    return maps
