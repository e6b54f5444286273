"""glove_emulator: an emulated CyberTouch II on a pseudo-terminal, without ROS, until Ctrl-C.

    rosrun cyberglove glove_emulator --link ~/ttyGLOVE
    python -m cyberglove.cli.glove_emulator --link ~/ttyGLOVE     (where the workspace is on PYTHONPATH)

It prints the pty path to give a reader or a cyberglove_server.
"""

from __future__ import annotations

import argparse
import sys

from bento_common.launcher import serve_until_stop_signal
from cyberglove.emulator.glove_sim import HAND_SOURCES, GloveSim, hand_from
from cyberglove.joints import joint_names


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="glove_emulator", description="An emulated CyberGlove on a pty.")
    parser.add_argument("--sensors", type=int, choices=(18, 22), default=18)
    parser.add_argument("--source", default="synthetic", choices=HAND_SOURCES)
    parser.add_argument("--file", default="", help="CSV of time and G_* angles [rad] for --source file")
    parser.add_argument("--link", default="", help="also make this symlink to the pty")
    args = parser.parse_args(argv)
    sim = GloveSim(args.sensors, hand_from(args.source, joint_names(args.sensors), args.file), link=args.link)
    sim.start()
    link = f" ({args.link})" if args.link else ""
    serve_until_stop_signal(f"glove_sim: {args.sensors}-sensor glove on {sim.port}{link}", sim.close)
    return 0


if __name__ == "__main__":
    sys.exit(main())
