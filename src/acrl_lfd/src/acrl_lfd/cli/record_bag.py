"""record_bag: rosbag record of the record phase into a bag that may not have a directory yet.

    record_bag BAG --size MB [--duration D] [--wait-for TOPIC] TOPIC [TOPIC ...]

BAG ending in ``.bag`` is the bag's name (rosbag -O; split chunks are BAG_0.bag, BAG_1.bag, ...); any
other BAG is a prefix, and rosbag appends the date (-o). ``~`` is expanded and the directory is made.
rosbag record runs as a child; SIGINT or SIGTERM (roslaunch stopping it, Ctrl-C) and the end of
--duration reach it as SIGINT, so the chunk being written is closed and indexed. (rosbag's own
--duration would, with --split, split the bag by time instead of stopping.) With --wait-for, recording
begins at the first message on that topic (in simulation: once the virtual subject is live).
"""

from __future__ import annotations

import argparse
import os
import sys

from acrl_lfd.demonstrations.rosbag_record import (
    parse_duration,
    rosbag_command,
    run_recording,
    wait_for_message,
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="record_bag", description=__doc__.split("\n\n")[0])
    parser.add_argument("bag", help="bag name (.bag) or prefix (a date is appended)")
    parser.add_argument("topics", nargs="+", help="topics to record")
    parser.add_argument("--size", type=int, required=True, help="MB per split chunk")
    parser.add_argument("--duration", default="", help="stop after this long (30, 30s, 2m, 1h)")
    parser.add_argument("--wait-for", default="", help="begin at the first message on this topic")
    return parser


def main(argv: list | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        duration = parse_duration(args.duration)
        command = rosbag_command(args.bag, args.topics, args.size)
        os.makedirs(os.path.dirname(command[3]), exist_ok=True)
    except (ValueError, OSError) as error:
        print(f"record_bag: {error}", file=sys.stderr)
        return 2
    if args.wait_for:
        print(f"record_bag: waiting for the first message on {args.wait_for}", flush=True)
        if not wait_for_message(args.wait_for):
            print(f"record_bag: stopped while waiting for {args.wait_for}", file=sys.stderr)
            return 1
    print(f"record_bag: recording {len(args.topics)} topics into {command[3]}", flush=True)
    return run_recording(command, duration)


if __name__ == "__main__":
    sys.exit(main())
