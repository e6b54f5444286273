"""check_config: validate arm and bento_trigno YAML files offline, before a launch needs them.

    rosrun bento_controller check_config config/bento_arm.yaml my_trigno.yaml
    python -m bento_controller.cli.check_config --kind arm my_arm.yaml

Lists every problem of every file, in file order, and exits with status 2 (the driver's status for a
bad configuration) when any file has one, 0 when all are usable. The kind of each file is told by
its keys (``bus``/``joints``: an arm; ``channels``/``groups``: a bento_trigno mapping) unless
``--kind`` says it.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable, Mapping, Sequence

from bento_common.errors import EXIT_BAD_CONFIG
from bento_common.validation import ConfigError, read_yaml_mapping
from bento_controller.config import load_arm_config
from bento_controller.mapping.emg_mapping import EmgMapping


def _arm(data: Mapping[str, Any], path: str) -> str:
    arm = load_arm_config(data, path)
    return f"arm configuration, {len(arm.joints)} joints on {arm.bus.port} (Protocol {arm.bus.protocol:.1f})"


def _trigno(data: Mapping[str, Any], path: str) -> str:
    mapping = EmgMapping.from_config(data, source=path)
    return (f"bento_trigno configuration, channels {', '.join(mapping.channel_names)} -> "
            f"{', '.join(mapping.joint_names)}")


KINDS: dict[str, Callable[[Mapping[str, Any], str], str]] = {"arm": _arm, "trigno": _trigno}


def kind_of(data: Mapping[str, Any]) -> str:
    return "trigno" if "channels" in data or "groups" in data else "arm"


def check_file(path: str, kind: str | None = None) -> tuple[bool, str]:
    """(usable, what to print) for one file."""
    try:
        data = read_yaml_mapping(path)
        summary = KINDS[kind or kind_of(data)](data, path)
    except ConfigError as error:
        return False, str(error)
    return True, f"{path}: OK ({summary})"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="check_config", description=__doc__.split("\n\n")[0])
    parser.add_argument("files", nargs="+", metavar="FILE", help="arm or bento_trigno YAML")
    parser.add_argument("--kind", choices=sorted(KINDS), help="what every FILE is (default: by its keys)")
    args = parser.parse_args(argv)
    usable = True
    for path in args.files:
        ok, text = check_file(path, args.kind)
        print(text, file=sys.stdout if ok else sys.stderr)
        usable = usable and ok
    return 0 if usable else EXIT_BAD_CONFIG


if __name__ == "__main__":
    sys.exit(main())
