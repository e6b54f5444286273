"""check_config: validate arm configuration files offline, before a launch needs them.

    rosrun bento_controller check_config config/bento_arm.yaml my_arm.yaml
    python -m bento_controller.cli.check_config my_arm.yaml

Lists every problem of every file, in file order, and exits with status 2 (the driver's status for a
bad configuration) when any file has one, 0 when all are usable. (bento_teleop's check_config does
the same for the teleoperation presets.)
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from bento_common.errors import EXIT_BAD_CONFIG
from bento_common.validation import ConfigError, read_yaml_mapping
from bento_controller.config import load_arm_config


def check_file(path: str) -> tuple[bool, str]:
    """(usable, what to print) for one file."""
    try:
        arm = load_arm_config(read_yaml_mapping(path), path)
    except ConfigError as error:
        return False, str(error)
    return True, (f"{path}: OK (arm configuration, {len(arm.joints)} joints on {arm.bus.port} "
                  f"(Protocol {arm.bus.protocol:.1f}))")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="check_config", description=__doc__.split("\n\n")[0])
    parser.add_argument("files", nargs="+", metavar="FILE", help="arm configuration YAML")
    args = parser.parse_args(argv)
    usable = True
    for path in args.files:
        ok, text = check_file(path)
        print(text, file=sys.stdout if ok else sys.stderr)
        usable = usable and ok
    return 0 if usable else EXIT_BAD_CONFIG


if __name__ == "__main__":
    sys.exit(main())
