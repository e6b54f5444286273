"""synthesize_demonstration: write a virtual subject's bicep-curl demonstration session as a bag.

    synthesize_demonstration OUT.bag [--duration S] [--seed N] [--tempo S] [--amplitude RAD]
                             [--variability F] [--noise-scale F] [--gain G] [--config subject.yaml]

The bag has the record phase's topics and types (config/lfd.yaml ``topics``); defaults come from
config/subject.yaml.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any

from acrl_lfd.config import load_config
from acrl_lfd.subject.recording import write_session
from acrl_lfd.subject.virtual_subject import VirtualSubject


def subject_overrides(args: argparse.Namespace, base: dict[str, Any]) -> dict[str, Any]:
    """The command line's changes to the subject configuration."""
    override: dict[str, Any] = {"session": {}, "task": {}, "sensors": {}}
    if args.duration is not None:
        override["session"]["duration"] = args.duration
    if args.seed is not None:
        override["session"]["seed"] = args.seed
    if args.start_time is not None:
        override["session"]["start_time"] = args.start_time
    for key in ("tempo", "amplitude", "variability"):
        value = getattr(args, key)
        if value is not None:
            override["task"][key] = value
    if args.gain is not None:
        override["sensors"]["gain"] = args.gain
    if args.noise_scale is not None:
        override["noise"] = {k: float(v) * args.noise_scale for k, v in base["noise"].items()}
    return override


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="synthesize_demonstration",
        description="Synthesize a bicep-curl demonstration session of a virtual subject as a bag.",
    )
    parser.add_argument("output", help="bag file to write")
    parser.add_argument("--config", help="subject YAML merged over config/subject.yaml")
    parser.add_argument("--lfd-config", help="pipeline YAML merged over config/lfd.yaml (topics, mapping)")
    parser.add_argument("--duration", type=float, help="session length [s]")
    parser.add_argument("--seed", type=int, help="random seed")
    parser.add_argument("--tempo", type=float, help="seconds per curl")
    parser.add_argument("--amplitude", type=float, help="elbow flexion per curl [rad]")
    parser.add_argument("--variability", type=float, help="trial-to-trial relative std")
    parser.add_argument("--noise-scale", type=float, help="multiply every sensor noise level")
    parser.add_argument("--gain", type=float, help="EMG sensor gain of the day (1 = the usual day)")
    parser.add_argument("--start-time", type=float, help="bag clock at the first sample [s since the epoch]")
    parser.add_argument("--compression", choices=("bz2", "lz4", "none"), default="bz2")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        lfd = load_config("lfd.yaml", args.lfd_config)
        base = load_config("subject.yaml", args.config)
        subject_config = load_config("subject.yaml", args.config, subject_overrides(args, base))
        started = time.time()
        session = VirtualSubject(subject_config, lfd).synthesize()
        counts = write_session(session, args.output, lfd["topics"], compression=args.compression)
    except (ValueError, OSError) as error:  # ConfigError is a ValueError
        print(f"synthesize_demonstration: {error}", file=sys.stderr)
        return 2
    size = os.path.getsize(args.output)
    print(
        f"wrote {args.output}: {session.duration:.1f} s of demonstration, {size / 1e6:.2f} MB, "
        f"in {time.time() - started:.1f} s"
    )
    for topic in sorted(counts):
        print(f"  {topic:<40} {counts[topic]:6d} messages")
    return 0


if __name__ == "__main__":
    sys.exit(main())
