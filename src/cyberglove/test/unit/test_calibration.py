"""Calibration: sr_cyberglove XML (piecewise-linear, degrees) and gain/offset JSON, to radians."""

from __future__ import annotations

import json
import math
import os

import pytest
import yaml

from cyberglove.calibration import CalibrationError, load_calibration
from cyberglove.joints import GLOVE_18_JOINT_NAMES, GLOVE_22_JOINT_NAMES

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config")

SR_EXAMPLE = """<Cyberglove_calibration>
  <Joint name="G_ThumbRotate">
    <calib raw_value="0.0"  calibrated_value="-60"/>
    <calib raw_value="0.42" calibrated_value="100"/>
  </Joint>
  <Joint name="G_WristPitch">
    <calib raw_value="0.8" calibrated_value="40"/>
    <calib raw_value="0.2" calibrated_value="-40"/>
    <calib raw_value="0.5" calibrated_value="0"/>
  </Joint>
</Cyberglove_calibration>
"""


TWO = ["G_ThumbRotate", "G_WristPitch"]


def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_sr_xml_is_piecewise_linear_in_degrees(tmp_path) -> None:
    cal = load_calibration(write(tmp_path, "hand.cal", SR_EXAMPLE)).for_joints(TWO)
    angles, outside = cal.apply([0.21, 0.65])
    assert angles[0] == pytest.approx(math.radians(20.0))
    assert angles[1] == pytest.approx(math.radians(20.0))  # points given out of order are sorted
    assert outside == 0


def test_readings_past_the_end_points_are_held_and_counted(tmp_path) -> None:
    cal = load_calibration(write(tmp_path, "hand.cal", SR_EXAMPLE)).for_joints(TWO)
    # 1.0 and above is where sr_cyberglove's lookup table reads one past its end.
    angles, outside = cal.apply([1.0, 0.1])
    assert angles == pytest.approx([math.radians(100.0), math.radians(-40.0)])
    assert outside == 2
    angles, outside = cal.apply([1.5, 0.8])
    assert angles[0] == pytest.approx(math.radians(100.0)) and outside == 1


def test_gain_offset_json(tmp_path) -> None:
    data = {"units": "deg", "joints": {"G_ThumbRotate": {"gain": 160, "offset": -60}}}
    cal = load_calibration(write(tmp_path, "hand.json", json.dumps(data))).for_joints(["G_ThumbRotate"])
    angles, outside = cal.apply([0.5])
    assert angles[0] == pytest.approx(math.radians(20.0)) and outside == 0
    assert cal.apply([1.2])[1] == 1
    data = {"units": "rad", "joints": {"G_ThumbRotate": {"gain": 2.0, "offset": 0.1}}}
    cal = load_calibration(write(tmp_path, "r.json", json.dumps(data))).for_joints(["G_ThumbRotate"])
    assert cal.apply([0.5])[0][0] == pytest.approx(1.1)


def test_the_id_names_file_and_content(tmp_path) -> None:
    a = load_calibration(write(tmp_path, "hand.cal", SR_EXAMPLE))
    b = load_calibration(write(tmp_path, "hand.cal", SR_EXAMPLE.replace("100", "101")))
    assert a.id.startswith("hand.cal@") and len(a.id) == len("hand.cal@") + 12
    assert a.id != b.id


@pytest.mark.parametrize("name, text, problem", [
    ("a.cal", "<Cyberglove_calibration><Joint", "not valid XML"),
    ("a.cal", "<Cyberglove_calibration/>", "no <Joint> elements"),
    ("a.cal", '<c><Joint name="G_A"><calib raw_value="0" calibrated_value="1"/></Joint></c>', "at least 2"),
    ("a.cal", '<c><Joint name="G_A"><calib raw_value="0" calibrated_value="1"/>'
              '<calib raw_value="0" calibrated_value="2"/></Joint></c>', "same raw_value"),
    ("a.cal", '<c><Joint name="G_A"><calib raw_value="x" calibrated_value="1"/>'
              '<calib raw_value="1" calibrated_value="nan"/></Joint></c>', "'x' is not a number"),
    ("a.cal", '<c><Joint name="G_A"><calib raw_value="0" calibrated_value="1"/>'
              '<calib raw_value="1" calibrated_value="nan"/></Joint></c>', "finite"),
    ("a.json", "{", "not valid JSON"),
    ("a.json", '{"joints": {"G_A": {"gain": 1}}}', "exactly 'gain' and 'offset'"),
    ("a.json", '{"units": "grad", "joints": {"G_A": {"gain": 1, "offset": 0}}}', "'grad'"),
    ("a.txt", "", "must end in"),
])
def test_bad_files_are_refused_with_the_reason(tmp_path, name: str, text: str, problem: str) -> None:
    with pytest.raises(CalibrationError, match=problem) as info:
        load_calibration(write(tmp_path, name, text))
    assert name in str(info.value)


def test_a_missing_file_is_a_calibration_error(tmp_path) -> None:
    with pytest.raises(CalibrationError, match="cannot read it"):
        load_calibration(str(tmp_path / "missing.cal"))


def test_every_joint_of_the_glove_must_be_calibrated(tmp_path) -> None:
    cal = load_calibration(write(tmp_path, "hand.cal", SR_EXAMPLE))
    with pytest.raises(CalibrationError, match="no calibration for G_ThumbMPJ"):
        cal.for_joints(GLOVE_18_JOINT_NAMES)


def test_the_emulated_gloves_calibration_matches_its_sensors() -> None:
    with open(os.path.join(CONFIG, "glove_sim.yaml")) as stream:
        ranges = yaml.safe_load(stream)["sensor_ranges"]
    cal = load_calibration(os.path.join(CONFIG, "calibration", "glove_sim.cal"))
    bound = cal.for_joints(GLOVE_22_JOINT_NAMES)
    for level in (0.0, 0.3, 1.0):
        angles, _ = bound.apply([level] * 22)
        for name, angle in zip(GLOVE_22_JOINT_NAMES, angles):
            lo, hi = ranges[name]
            assert angle == pytest.approx(lo + (hi - lo) * level, abs=1e-5), name
