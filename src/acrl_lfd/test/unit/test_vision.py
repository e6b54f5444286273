"""The vision core: frame encodings, HSV ranges, the object decision, calibration, and rendered frames."""

from __future__ import annotations

import os

import cv2
import numpy as np
import pytest

from acrl_lfd.cli.calibrate_vision import frames_from_folders
from acrl_lfd.cli.calibrate_vision import main as calibrate_main
from acrl_lfd.emulator.camera import CameraScene
from acrl_lfd.vision.calibration import calibrate
from acrl_lfd.vision.config import (
    NONE,
    ObjectRange,
    VisionConfig,
    load_vision_config,
    parse_vision_config,
    save_vision_config,
)
from acrl_lfd.vision.image import FrameError, downscale, to_bgr
from acrl_lfd.vision.monitor import FrameMonitor
from acrl_lfd.vision.objects import FrameSkipper, ObjectDetector, decide
from acrl_lfd.vision.overlay import mask_overlay
from bento_common.diagnostics import ERROR, OK, STALE, WARN
from bento_common.validation import ConfigError

CONFIG_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "config")
OBJECTS = ("blue_ball", "red_sponge", "yellow_ball")


@pytest.fixture(scope="module")
def shipped():
    return load_vision_config(os.path.join(CONFIG_DIR, "vision.yaml"))


@pytest.fixture(scope="module")
def scene():
    return CameraScene.from_file(os.path.join(CONFIG_DIR, "camera_scene.yaml"))


def solid_hsv(h_deg: float, s: float, v: float, size=(8, 8)) -> np.ndarray:
    """A BGR frame of one colour given in degrees and fractions."""
    hsv = np.zeros((*size, 3), np.uint8)
    hsv[...] = (round(h_deg / 2.0) % 180, round(s * 255), round(v * 255))
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)


def one_object(**kw) -> VisionConfig:
    base = {"name": "thing", "id": 1, "hue": (200.0, 240.0), "saturation": (0.5, 1.0), "value": (0.2, 1.0),
            "min_fraction": 0.5}
    base.update(kw)
    return VisionConfig((ObjectRange(**base),))


# Encodings ------------------------------------------------------------------------------------------

def test_rgb8_and_bgr8_frames_of_one_colour_give_the_same_bgr():
    rgb = np.zeros((4, 5, 3), np.uint8)
    rgb[..., 0] = 250  # red
    assert to_bgr(rgb, "rgb8")[0, 0].tolist() == [0, 0, 250]
    assert to_bgr(rgb[..., ::-1], "bgr8")[0, 0].tolist() == [0, 0, 250]


def test_four_channel_and_mono_frames_become_bgr():
    rgba = np.zeros((2, 2, 4), np.uint8)
    rgba[..., 2] = 200
    rgba[..., 3] = 17
    assert to_bgr(rgba, "rgba8")[0, 0].tolist() == [200, 0, 0]
    mono = np.full((3, 3), 90, np.uint8)
    assert to_bgr(mono, "mono8").shape == (3, 3, 3)
    assert to_bgr(mono, "mono8")[1, 1].tolist() == [90, 90, 90]


@pytest.mark.parametrize(
    ("frame", "encoding", "words"),
    [
        (np.zeros((2, 2, 3), np.uint8), "yuv422", "unsupported image encoding 'yuv422'"),
        (np.zeros((2, 2), np.uint8), "rgb8", "height x width x 3"),
        (np.zeros((2, 2, 3), np.uint8), "mono8", "height x width x 1"),
        (np.zeros((2, 2, 3), np.uint16), "rgb8", "must be uint8"),
        (np.zeros((0, 2, 3), np.uint8), "rgb8", "height x width x 3"),
    ],
)
def test_frames_that_cannot_be_read_are_refused_with_the_reason(frame, encoding, words):
    with pytest.raises(FrameError, match=words):
        to_bgr(frame, encoding)


def test_downscale_averages_pixel_areas():
    bgr = np.zeros((4, 4, 3), np.uint8)
    bgr[:2, :2] = 200
    small = downscale(bgr, 2)
    assert small.shape == (2, 2, 3)
    assert small[0, 0].tolist() == [200, 200, 200] and small[1, 1].tolist() == [0, 0, 0]
    assert downscale(bgr, 1) is bgr
    with pytest.raises(ValueError, match=">= 1"):
        downscale(bgr, 0)


# Ranges and the decision ----------------------------------------------------------------------------

@pytest.mark.parametrize(
    ("hue", "inside"), [(200, True), (220, True), (240, True), (190, False), (250, False)]
)
def test_a_hue_range_matches_the_hues_inside_it(hue, inside):
    detection = ObjectDetector(one_object()).detect(solid_hsv(hue, 0.8, 0.8), "bgr8")
    assert detection.fractions[0] == pytest.approx(1.0 if inside else 0.0)
    assert detection.object == ("thing" if inside else NONE)


@pytest.mark.parametrize(("hue", "inside"), [(350, True), (0, True), (8, True), (30, False), (320, False)])
def test_a_red_range_wraps_through_zero_degrees(hue, inside):
    detection = ObjectDetector(one_object(hue=(340.0, 12.0))).detect(solid_hsv(hue, 0.8, 0.8), "bgr8")
    assert detection.fractions[0] == pytest.approx(1.0 if inside else 0.0)


def test_grey_and_dark_pixels_are_outside_a_saturated_range():
    detector = ObjectDetector(one_object())
    assert detector.detect(solid_hsv(220, 0.2, 0.8), "bgr8").fractions[0] == 0.0
    assert detector.detect(solid_hsv(220, 0.8, 0.1), "bgr8").fractions[0] == 0.0


def test_the_fraction_counts_the_share_of_pixels_in_range():
    frame = solid_hsv(0, 0.0, 0.8, size=(10, 10))
    frame[:3] = solid_hsv(220, 0.9, 0.9, size=(3, 10))
    detector = ObjectDetector(one_object(min_fraction=0.25))
    assert detector.detect(frame, "bgr8").fractions[0] == pytest.approx(0.3)


def test_the_decision_takes_the_largest_fraction_over_its_threshold_and_says_none_otherwise(shipped):
    assert decide(shipped, np.array([0.30, 0.10, 0.0])) == ("blue_ball", 1)
    assert decide(shipped, np.array([0.01, 0.0, 0.004])) == ("yellow_ball", 3)  # blue under its 0.02
    assert decide(shipped, np.array([0.019, 0.019, 0.002])) == (NONE, 0)


def test_frame_skipper_lets_one_frame_in_every_skip_plus_one_through():
    skipper = FrameSkipper(2)
    assert [skipper() for _ in range(7)] == [True, False, False, True, False, False, True]
    assert all(FrameSkipper(0)() for _ in range(3))
    with pytest.raises(ValueError):
        FrameSkipper(-1)


# Configuration --------------------------------------------------------------------------------------

def test_the_shipped_file_lists_the_three_objects_in_signal_order(shipped):
    assert shipped.names == list(OBJECTS)
    assert [shipped.id_of(n) for n in (*OBJECTS, NONE)] == [1, 2, 3, 0]
    assert shipped.objects[1].wraps and not shipped.objects[0].wraps


def test_every_problem_of_a_vision_file_is_reported_at_once():
    bad = {"objects": [
        {"name": "a", "id": 1, "hue": [0, 30], "saturation": [0.9, 0.1], "value": [0, 1],
         "min_fraction": 0.1},
        {"name": "a", "id": 1, "hue": [0, 400], "saturation": [0, 1], "value": [0, 1], "min_fraction": 0.1},
        {"name": "none", "id": 0, "hue": [0, 30], "saturation": [0, 1], "value": [0, 1], "min_fraction": 0},
    ], "processing": {"downscale": 0}}
    with pytest.raises(ConfigError) as caught:
        parse_vision_config(bad, "bad.yaml")
    text = str(caught.value)
    for words in ("objects[0] (a).saturation: min 0.9 is above max 0.1", "name 'a' is used twice",
                  "id 1 is used twice", "hue[1]: must be at most 360", "'none' is the name of seeing",
                  "id 0 is not an integer in 1-255", "min_fraction", "downscale", "bad.yaml"):
        assert words in text


def test_a_saved_configuration_loads_back_the_same(tmp_path, shipped):
    path = tmp_path / "v.yaml"
    save_vision_config(shipped, path, ["a comment"])
    assert path.read_text().startswith("# a comment\n")
    assert load_vision_config(path) == shipped


# Rendered frames ------------------------------------------------------------------------------------

def rendered_session(scene, seed: int, count: int):
    """(label, approach, RGB frame): each object and the empty scene in turn, at every approach."""
    rng = np.random.default_rng(seed)
    labels = [*OBJECTS, NONE]
    for k in range(count):
        label = labels[k % len(labels)]
        approach = (k // len(labels)) / max(1, count // len(labels) - 1)
        yield label, approach, scene.render(label, approach, rng)


@pytest.mark.parametrize("encoding", ["rgb8", "bgr8"])
def test_the_shipped_ranges_classify_every_rendered_frame(shipped, scene, encoding):
    detector = ObjectDetector(shipped)
    wrong = []
    for label, approach, rgb in rendered_session(scene, seed=3, count=80):
        frame = rgb if encoding == "rgb8" else np.ascontiguousarray(rgb[..., ::-1])
        detection = detector.detect(frame, encoding)
        if detection.object != label:
            wrong.append((label, approach, detection.object, detection.fractions.round(4).tolist()))
    assert wrong == []


def test_full_size_and_downscaled_frames_give_the_same_decisions(shipped, scene):
    full, small = ObjectDetector(shipped, 1), ObjectDetector(shipped, 4)
    for _, _, rgb in rendered_session(scene, seed=5, count=16):
        assert full.detect(rgb, "rgb8").object == small.detect(rgb, "rgb8").object


def test_a_mono_camera_sees_no_coloured_object(shipped, scene):
    detector = ObjectDetector(shipped)
    for _, _, rgb in rendered_session(scene, seed=4, count=8):
        detection = detector.detect(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY), "mono8")
        assert detection.object == NONE and float(detection.fractions.max()) == 0.0


def test_the_debug_overlay_paints_each_mask_in_its_display_colour(shipped, scene):
    rgb = scene.render("red_sponge", 0.5, np.random.default_rng(0))
    detection = ObjectDetector(shipped).detect(rgb, "rgb8", keep_masks=True)
    overlay = mask_overlay(detection, shipped)
    r, g, b = shipped.objects[1].display
    assert overlay.shape == detection.frame.shape
    painted = np.all(overlay == (b, g, r), axis=2)
    assert painted.sum() == int(np.count_nonzero(detection.masks[1])) > 0
    with pytest.raises(ValueError, match="keep_masks"):
        mask_overlay(ObjectDetector(shipped).detect(rgb, "rgb8"), shipped)


# Calibration ----------------------------------------------------------------------------------------

def labelled_frames(scene, seed: int, per_label: int):
    rng = np.random.default_rng(seed)
    for label in (*OBJECTS, NONE):
        for k in range(per_label):
            rgb = scene.render(label, k / max(1, per_label - 1), rng)
            yield label, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)


def test_calibrated_ranges_classify_frames_they_were_not_learned_from(scene):
    config, report = calibrate(labelled_frames(scene, seed=11, per_label=4), names=OBJECTS)
    assert report.correct == report.frames == 16
    assert config.names == list(OBJECTS) and [o.id for o in config.objects] == [1, 2, 3]
    assert config.objects[1].wraps  # red runs through 0 degrees
    for name, (own, other) in report.separation.items():
        assert own > 10 * max(other, 1e-4), name
    detector = ObjectDetector(config)
    wrong = [(label, d.object) for label, _, rgb in rendered_session(scene, seed=12, count=60)
             if (d := detector.detect(rgb, "rgb8")).object != label]
    assert wrong == []


def test_calibration_without_none_frames_reads_the_background_from_the_border(scene):
    frames = [(label, f) for label, f in labelled_frames(scene, seed=13, per_label=3) if label != NONE]
    config, report = calibrate(frames)
    assert report.correct == report.frames and config.names == list(OBJECTS)


@pytest.mark.parametrize(
    ("pairs", "names", "words"),
    [
        ([], None, "no labelled frames"),
        ([("none", np.zeros((8, 8, 3), np.uint8))], None, "every frame is labelled 'none'"),
        ([("a", np.zeros((8, 8, 3), np.uint8))], ["b"], "not in the list: a"),
        ([("a", np.zeros((8, 8, 3), np.uint8))], ["a", "b"], "no labelled frame shows b"),
        ([("a", np.zeros((8, 8, 3), np.uint8))], None, "differs from the background"),
    ],
)
def test_calibration_refuses_what_it_cannot_learn_from(pairs, names, words):
    with pytest.raises(ValueError, match=words):
        calibrate(pairs, names)


def test_the_calibration_command_learns_from_folders_and_writes_a_loadable_file(tmp_path, scene, capsys):
    root = tmp_path / "frames"
    for k, (label, bgr) in enumerate(labelled_frames(scene, seed=21, per_label=3)):
        (root / label).mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(root / label / f"{k:03d}.png"), bgr)
    (root / "notes.txt").write_text("not a label folder")
    assert len(list(frames_from_folders(str(root)))) == 12
    out = tmp_path / "learned.yaml"
    assert calibrate_main(["--frames", str(root), "--names", ",".join(OBJECTS), "--out", str(out)]) == 0
    assert "12/12 calibration frames classified as labelled" in capsys.readouterr().out
    learned = load_vision_config(out)
    assert learned.names == list(OBJECTS)
    assert calibrate_main(["--frames", str(tmp_path / "missing"), "--out", str(out)]) == 2
    assert "no folder" in capsys.readouterr().err


# Health ---------------------------------------------------------------------------------------------

def test_the_monitor_reports_silence_keeping_up_falling_behind_and_bad_frames():
    monitor = FrameMonitor(window=1.0, budget=0.01)
    assert monitor.status(0.0).level == STALE
    for k in range(10):
        monitor.received(k * 0.1)
        monitor.processed(k * 0.1, 0.002)
    status = monitor.status(0.95)
    assert status.level == OK and "10.0 frames/s" in status.message
    slow = FrameMonitor(window=1.0, budget=0.01)
    slow.received(0.0)
    slow.processed(0.0, 0.05)
    assert slow.status(0.5).level == WARN and "~downscale" in slow.status(0.5).message
    bad = FrameMonitor(window=1.0)
    bad.received(0.0)
    bad.failed("unsupported image encoding 'yuv422'")
    assert bad.status(0.5).level == ERROR and "yuv422" in bad.status(0.5).message
    assert monitor.status(5.0).level == STALE
