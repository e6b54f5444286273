"""Named learning presets (tile coder + learner parameters), kept in ``config/learning.yaml``.

Typical use::

    preset = load_preset("study1")
    coder = TileCoder.from_config(preset["tiles"])
    learner = ACRL.from_config(preset["acrl"], coder.size, coder.num_active, seed=0)
"""

from __future__ import annotations

import copy
import os
from functools import lru_cache
from pathlib import Path
from typing import Any

import yaml

PRESETS_FILE = "learning.yaml"


def default_presets_path() -> Path:
    """The package's ``config/learning.yaml``: next to the sources, or in the installed share directory."""
    here = Path(__file__).resolve().parents[2] / "config" / PRESETS_FILE
    if here.is_file():
        return here
    try:
        import rospkg

        return Path(rospkg.RosPack().get_path("acrl_lfd")) / "config" / PRESETS_FILE
    except Exception as exc:  # rospkg missing or the package not on ROS_PACKAGE_PATH
        raise FileNotFoundError(f"cannot find acrl_lfd's {PRESETS_FILE} (looked at {here})") from exc


@lru_cache(maxsize=None)
def _read(path: str, mtime: float) -> dict:
    with open(path) as f:
        data = yaml.safe_load(f)
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping of preset names")
    return data


def _load_all(path: str | os.PathLike | None) -> tuple[dict, str]:
    p = Path(path) if path is not None else default_presets_path()
    return _read(str(p), p.stat().st_mtime), str(p)


def preset_names(path: str | os.PathLike | None = None) -> list:
    """Names of the presets in the file (default: the package's)."""
    data, _ = _load_all(path)
    return sorted(data)


def load_preset(name: str, path: str | os.PathLike | None = None) -> dict[str, Any]:
    """A deep copy of preset ``name`` (``study1``, ``study2``, ``gvf``, ...), checked for its sections."""
    data, where = _load_all(path)
    if name not in data:
        raise KeyError(f"no preset {name!r} in {where}; known: {', '.join(sorted(data))}")
    preset = copy.deepcopy(data[name])
    if not isinstance(preset, dict) or "tiles" not in preset:
        raise ValueError(f"preset {name!r} in {where} needs a 'tiles' section")
    if "acrl" not in preset and "td" not in preset:
        raise ValueError(f"preset {name!r} in {where} needs an 'acrl' or a 'td' section")
    preset["name"] = name
    return preset
