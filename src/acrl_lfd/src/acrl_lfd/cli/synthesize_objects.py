"""synthesize_objects: the three-object reaching sessions of Chapter 5 as bags (the GVF fixtures).

    python -m acrl_lfd.cli.synthesize_objects OUT_DIR [--session train --session test] [--task FILE]
                                          [--duration S] [--seed N]

Each session of config/object_task.yaml (or ``--task``) is written as ``OUT_DIR/objects_<name>.bag``:
/myo_emg, /bento/joint_states, /lfd/targets, /camera_sim/scene and /vision/object (the vision node's
answer on a frame rendered from each scene state). The fixtures in tests/bags were made with
``python -m acrl_lfd.cli.synthesize_objects tests/bags``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from acrl_lfd.config import load_config, package_config_path
from acrl_lfd.subject.object_recording import synthesize_object_session, task_sessions
from acrl_lfd.subject.object_task import check_task
from acrl_lfd.vision.config import load_vision_config
from bento_common.validation import read_yaml_mapping


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="synthesize_objects", description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="folder for the bags")
    parser.add_argument("--task", help="object task YAML (default: the package's config/object_task.yaml)")
    parser.add_argument("--vision", help="vision YAML for the recorded answers (default: config/vision.yaml)")
    parser.add_argument("--session", action="append", help="which sessions of the task file (default: all)")
    parser.add_argument("--duration", type=float, help="override every session's length [s]")
    parser.add_argument("--seed", type=int, help="override every session's seed")
    parser.add_argument("--compression", choices=("bz2", "lz4", "none"), default="bz2")
    return parser


def main(argv: list | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        task_path = args.task or package_config_path("acrl_lfd", "object_task.yaml")
        task = read_yaml_mapping(task_path, "object task")
        check_task(task, task_path)
        vision = load_vision_config(args.vision or package_config_path("acrl_lfd", "vision.yaml"))
        names = task_sessions(task, task_path, vision, args.session)
        lfd = load_config("lfd.yaml")
        for name in names:
            started = time.time()
            out, session, result = synthesize_object_session(task, name, lfd, vision, args.out, args.duration,
                                                             args.seed, args.compression)
            print(
                f"wrote {out}: {session.session.duration:.0f} s, {len(session.trial_objects)} trials, "
                f"{os.path.getsize(out) / 1e6:.2f} MB, in {time.time() - started:.0f} s; "
                f"{result['misclassified']} of {result['frames']} rendered frames misclassified"
            )
            for topic, count in sorted(result["counts"].items()):
                print(f"  {topic:<24} {count:7d} messages")
    except (ValueError, OSError, KeyError) as error:  # ConfigError is a ValueError
        print(f"synthesize_objects: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
