"""Command line: learn the objects' HSV ranges from labelled frames or a bag, and write a vision YAML.

Labelled frames are image files in one folder per label (``blue_ball/001.png``, ``none/001.png``, ...).
A bag needs the camera's image topic and a label topic whose messages name the object in view (a
``std_msgs/String``, or any message with an ``object`` field such as the fixture's scene state); each
frame takes the latest label before it. Example::

    python -m acrl_lfd.vision.calibrate --frames labelled/ --out my_vision.yaml
    python -m acrl_lfd.vision.calibrate --bag session.bag --image-topic /camera/image_raw \\
        --label-topic /camera_sim/scene --out my_vision.yaml
"""

from __future__ import annotations

import argparse
import bisect
import os
import sys
from typing import Iterator

import cv2
import numpy as np

from acrl_lfd.vision.calibration import CalibrationOptions, calibrate
from acrl_lfd.vision.config import save_vision_config
from acrl_lfd.vision.image import to_bgr

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".tif", ".tiff")


def frames_from_folders(root: str) -> Iterator[tuple]:
    """(label, BGR frame) for every image file in ``root``/<label>/."""
    if not os.path.isdir(root):
        raise FileNotFoundError(f"no folder {root}")
    for label in sorted(os.listdir(root)):
        folder = os.path.join(root, label)
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            if not name.lower().endswith(IMAGE_SUFFIXES):
                continue
            frame = cv2.imread(os.path.join(folder, name), cv2.IMREAD_COLOR)
            if frame is None:
                raise ValueError(f"cannot read image {os.path.join(folder, name)}")
            yield label, frame


def _label_of(msg: object) -> str:
    for attribute in ("object", "data"):
        value = getattr(msg, attribute, None)
        if isinstance(value, str):
            return value
    raise ValueError(f"label messages of type {getattr(msg, '_type', type(msg).__name__)} have no "
                     "'object' or 'data' string field")


def image_array(msg: object) -> tuple:
    """(array, encoding) of a sensor_msgs/Image, read with cv_bridge."""
    from cv_bridge import CvBridge

    return CvBridge().imgmsg_to_cv2(msg, desired_encoding="passthrough"), msg.encoding


def frames_from_bag(path: str, image_topic: str, label_topic: str, every: int = 1) -> Iterator[tuple]:
    """(label, BGR frame) for every ``every``-th image of the bag, labelled by the latest label message."""
    import rosbag

    with rosbag.Bag(path) as bag:
        label_times, labels = [], []
        for _, msg, t in bag.read_messages(topics=[label_topic]):
            stamp = msg.header.stamp.to_sec() if hasattr(msg, "header") else t.to_sec()
            label_times.append(stamp)
            labels.append(_label_of(msg))
        if not labels:
            raise ValueError(f"{path} has no messages on the label topic {label_topic}")
        count = 0
        for _, msg, t in bag.read_messages(topics=[image_topic]):
            count += 1
            if (count - 1) % every:
                continue
            stamp = msg.header.stamp.to_sec() if msg.header.stamp.to_sec() > 0 else t.to_sec()
            k = bisect.bisect_right(label_times, stamp) - 1
            if k < 0:
                continue
            array, encoding = image_array(msg)
            yield labels[k], to_bgr(np.asarray(array), encoding)
        if count == 0:
            raise ValueError(f"{path} has no messages on the image topic {image_topic}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--frames", help="folder with one sub-folder of image files per label")
    source.add_argument("--bag", help="bag with an image topic and a label topic")
    parser.add_argument("--image-topic", default="/camera/image_raw")
    parser.add_argument("--label-topic", default="/camera_sim/scene")
    parser.add_argument("--every", type=int, default=1, help="use every N-th image of the bag")
    parser.add_argument("--names",
                        help="objects in signal order, comma-separated (default: as labels appear)")
    parser.add_argument("--downscale", type=int, default=CalibrationOptions.downscale)
    parser.add_argument("--coverage", type=float, default=CalibrationOptions.coverage)
    parser.add_argument("--out", required=True, help="vision YAML to write")
    return parser


def main(argv: list | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        pairs = list(frames_from_folders(args.frames) if args.frames
                     else frames_from_bag(args.bag, args.image_topic, args.label_topic, max(1, args.every)))
        names = [n.strip() for n in args.names.split(",")] if args.names else None
        options = CalibrationOptions(coverage=args.coverage, downscale=args.downscale)
        config, report = calibrate(pairs, names, options)
    except (OSError, ValueError) as error:
        print(f"calibrate: {error}", file=sys.stderr)
        return 2
    source = args.frames or args.bag
    origin = os.path.basename(source.rstrip("/"))
    header = [f"Learned by acrl_lfd.vision.calibrate from {origin}", *report.lines()]
    save_vision_config(config, args.out, header)
    print("\n".join(report.lines()))
    print(f"wrote {args.out}")
    return 0 if report.correct == report.frames else 1


if __name__ == "__main__":
    sys.exit(main())
