"""bento_trigno mapping presets on disk: load and validate at start-up, save the tuned values back.

Saving is atomic (write a temporary file beside the target, then rename), so a crash or a full disk
mid-save never leaves a truncated preset where a good one was.
"""

from __future__ import annotations

import errno
import os
from typing import Any

import yaml

from bento_common.files import write_text_atomically
from bento_common.validation import read_yaml_mapping
from bento_teleop.mapping.emg_mapping import EmgMapping
from bento_teleop.mapping.emg_schema import WHAT

SAVED_HEADER = (
    "# bento_trigno mapping, saved by bento_trigno's ~save_config service (schema: docs/bento_trigno.md).\n"
)


def read_mapping_config(path: str) -> dict[str, Any]:
    """The configuration dict in a YAML file; a missing, unreadable or malformed file is a ConfigError."""
    return read_yaml_mapping(path, WHAT)


def load_mapping(path: str) -> EmgMapping:
    """Read and validate a preset; every problem is listed, each naming the file and the key."""
    return EmgMapping.from_config(read_mapping_config(path), source=path)


def save_mapping(path: str, mapping: EmgMapping) -> None:
    """Write the mapping's current configuration (tuned gains, thresholds, maxima) to ``path``."""
    text = SAVED_HEADER + yaml.safe_dump(mapping.to_config(), default_flow_style=None, sort_keys=False)
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):  # a mistyped ~save_file must fail the save, not make a new tree
        raise FileNotFoundError(errno.ENOENT, "no such directory", directory)
    write_text_atomically(path, text)
