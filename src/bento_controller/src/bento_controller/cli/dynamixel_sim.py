"""dynamixel_sim_cli: the servo-bus emulator without ROS, on a pseudo-terminal until interrupted.

    rosrun bento_controller dynamixel_sim_cli --config config/bento_arm.yaml --link ~/.ros/ttyBENTO
    python -m bento_controller.cli.dynamixel_sim --config config/mx2_arm.yaml --fault missing:3

Prints ``PORT <path>`` once the port is served (and every ``--fault`` applied), so a script can
wait for that line; exits 0 after SIGINT/SIGTERM, 2 for a bad configuration or fault, 3 when the
pty or its link cannot be made (the nodes' statuses, ``bento_common.errors``).
"""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Sequence

from bento_common.errors import EXIT_BAD_CONFIG, EXIT_STARTUP_FAILED
from bento_common.launcher import StopSignals
from bento_controller.emulator.dynamixel_sim import DynamixelSim
from bento_controller.emulator.faults import parse_fault


def build_arg_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dynamixel_sim_cli",
        description="Emulate the Dynamixel MX servos of an arm configuration on a pseudo-terminal.",
    )
    parser.add_argument("--config", required=True, help="arm configuration YAML (bus + joints)")
    parser.add_argument("--link", default=None, help="symlink the pty to this path (e.g. ~/.ros/ttyBENTO)")
    parser.add_argument("--protocol", type=float, default=None, help="override the protocol (1.0 or 2.0)")
    parser.add_argument(
        "--return-delay-us",
        type=int,
        default=None,
        help="Return Delay Time of every servo [us]; default: the factory 500 us",
    )
    parser.add_argument("--no-wire-time", action="store_true", help="answer at pty speed, no bus timing")
    parser.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="KIND[:ID[:ARG]]",
        help="inject a fault at start-up (repeatable): missing:ID, alarm:ID:KIND, drop:ID:COUNT, "
        "corrupt:ID:COUNT (ID 0 = any, COUNT -1 = all), latency:SECONDS, vanish:REAPPEAR_S",
    )
    parser.add_argument("--verbose", action="store_true")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_arg_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO, format="%(levelname)s %(message)s"
    )
    try:
        sim = DynamixelSim.from_arm_config(
            args.config,
            link=args.link,
            protocol=args.protocol,
            return_delay_us=args.return_delay_us,
            wire_time=not args.no_wire_time,
        )
        faults = [parse_fault(spec) for spec in args.fault]
    except (ValueError, OSError, KeyError) as exc:
        print(f"dynamixel_sim: {exc}", file=sys.stderr)
        return EXIT_BAD_CONFIG
    with StopSignals() as stop:  # from before the start: a signal while it starts still stops it
        try:
            port = sim.start()
        except OSError as exc:
            print(f"dynamixel_sim: {exc}", file=sys.stderr)
            return EXIT_STARTUP_FAILED
        ids = ", ".join(f"{s.id}:{s.model}" for s in sim.bus.servos)
        print(f"dynamixel_sim: Protocol {sim.bus.protocol:.1f} at {sim.bus.baud} bps, servos {ids}",
              flush=True)
        for fault in faults:  # in effect before PORT is printed, so a script waiting for it can rely on them
            print(f"dynamixel_sim: {sim.inject(**fault)}", flush=True)
        print(f"PORT {port}", flush=True)
        try:
            stop.wait(0.2)
        finally:
            sim.stop()
            print(f"dynamixel_sim: {sim.timing_report()}", flush=True)
    return 0

if __name__ == "__main__":
    sys.exit(main())
