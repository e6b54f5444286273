"""calibrate_vision: learn the objects' HSV ranges from labelled frames or a bag, and write a vision YAML.

Labelled frames are image files in one folder per label (``blue_ball/001.png``, ``none/001.png``, ...).
A bag needs the camera's image topic and a label topic whose messages name the object in view (a
``std_msgs/String``, or any message with an ``object`` field such as the fixture's scene state); each
frame takes the latest label before it. Example::

    python -m acrl_lfd.cli.calibrate_vision --frames labelled/ --out my_vision.yaml
    python -m acrl_lfd.cli.calibrate_vision --bag session.bag --image-topic /camera/image_raw \\
        --label-topic /camera_sim/scene --out my_vision.yaml
"""

from __future__ import annotations

import argparse
import os
import sys

from acrl_lfd.vision.calibration import CalibrationOptions, calibrate
from acrl_lfd.vision.config import save_vision_config
from acrl_lfd.vision.labelled_frames import frames_from_bag, frames_from_folders


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="calibrate_vision", description=__doc__.split("\n\n")[0],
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
        print(f"calibrate_vision: {error}", file=sys.stderr)
        return 2
    source = args.frames or args.bag
    origin = os.path.basename(source.rstrip("/"))
    header = [f"Learned by calibrate_vision from {origin}", *report.lines()]
    save_vision_config(config, args.out, header)
    print("\n".join(report.lines()))
    print(f"wrote {args.out}")
    return 0 if report.correct == report.frames else 1


if __name__ == "__main__":
    sys.exit(main())
