"""Named learning presets (tile coder + learner parameters), kept in ``config/learning.yaml``.

Typical use::

    preset = load_preset("study1")
    coder = TileCoder.from_config(preset["tiles"])
    learner = ACRL.from_config(preset["acrl"], coder.size, coder.num_active, seed=0)

The whole file is checked against its schema (:mod:`acrl_lfd.schemas`) when it is read, so a mistake in
any preset is reported with the file and the key, before anything is built from it.
"""

from __future__ import annotations

import copy
import os
from functools import lru_cache
from typing import Any

from acrl_lfd.config import check_config, package_config_path
from bento_common.validation import read_yaml_mapping

PRESETS_FILE = "learning.yaml"


@lru_cache(maxsize=None)
def _read(path: str, mtime: float) -> dict:
    data = read_yaml_mapping(path, "learning presets")
    check_config(PRESETS_FILE, data, path)
    return data


def _load_all(path: str | os.PathLike | None) -> tuple[dict, str]:
    where = str(path) if path is not None else package_config_path("acrl_lfd", PRESETS_FILE)
    try:
        mtime = os.stat(where).st_mtime
    except OSError:
        mtime = 0.0  # read_yaml_mapping reports the missing file
    return _read(where, mtime), where


def preset_names(path: str | os.PathLike | None = None) -> list:
    """Names of the presets in the file (default: the package's)."""
    data, _ = _load_all(path)
    return sorted(data)


def load_preset(name: str, path: str | os.PathLike | None = None) -> dict[str, Any]:
    """A deep copy of preset ``name`` (``study1``, ``study2``, ``gvf``, ...)."""
    data, where = _load_all(path)
    if name not in data:
        raise KeyError(f"no preset {name!r} in {where}; known: {', '.join(sorted(data))}")
    preset = copy.deepcopy(data[name])
    preset["name"] = name
    return preset
