"""check_config: validate bento_trigno and bento_cyberglove presets offline, before a launch needs them.

    rosrun bento_teleop check_config $(rospack find bento_teleop)/config/bento_trigno.yaml my_myo.yaml
    rosrun bento_teleop check_config --arm my_arm.yaml my_glove.yaml

Lists every problem of every preset, in file order, and exits with status 2 (the nodes' status for a
bad preset) when any has one, 0 when all are usable. An EMG preset is told from a glove preset by its
``groups``. A glove preset's joints and limits are those of an arm configuration: with ``--arm`` they
are checked against it, without it only the preset itself is.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Mapping, Sequence

from bento_common.errors import EXIT_BAD_CONFIG
from bento_common.validation import ConfigError, read_yaml_mapping
from bento_controller.config import ArmConfig, load_arm_config
from bento_teleop.mapping.emg_mapping import EmgMapping
from bento_teleop.mapping.glove_mapping import GloveMapping
from bento_teleop.mapping.glove_schema import validate_glove_mapping


def summary(path: str, data: Mapping[str, Any], arm: ArmConfig | None) -> str:
    """What the preset drives; ConfigError when it cannot drive anything."""
    if "groups" in data:
        emg = EmgMapping.from_config(data, source=path)
        return (f"bento_trigno configuration, {emg.source.type} channels {', '.join(emg.channel_names)} -> "
                f"{', '.join(emg.joint_names)}")
    if arm is None:
        validate_glove_mapping(data, path)
        joints = [str(channel.get("joint")) for channel in data["channels"]]
        return f"bento_cyberglove configuration -> {', '.join(joints)} (joint limits not checked: no --arm)"
    glove = GloveMapping.from_config(data, arm, source=path)
    return f"bento_cyberglove configuration -> {', '.join(glove.joint_names)} within the arm's limits"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="check_config", description=__doc__.split("\n\n")[0])
    parser.add_argument("presets", nargs="+", metavar="PRESET", help="bento_trigno or bento_cyberglove YAML")
    parser.add_argument("--arm", metavar="FILE", help="the arm configuration a glove preset drives")
    args = parser.parse_args(argv)
    try:
        arm = load_arm_config(args.arm) if args.arm else None
    except ConfigError as error:
        print(error, file=sys.stderr)
        return EXIT_BAD_CONFIG
    status = 0
    for path in args.presets:
        try:
            print(f"{path}: OK ({summary(path, read_yaml_mapping(path), arm)})")
        except ConfigError as error:
            print(error, file=sys.stderr)
            status = EXIT_BAD_CONFIG
    return status
