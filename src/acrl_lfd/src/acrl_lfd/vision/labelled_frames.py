"""Labelled frames for calibration: image files in one folder per label, or a bag's camera images each
labelled by the latest message of a label topic (the object in view)."""

from __future__ import annotations

import bisect
import os
from typing import Iterator

import cv2
import numpy as np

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
