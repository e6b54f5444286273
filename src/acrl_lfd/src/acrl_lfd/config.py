"""Loading the pipeline's YAML configuration (config/lfd.yaml, config/subject.yaml) and finding it.

Configuration files live in each package's ``config/`` directory. In a source checkout or a catkin devel
space the Python package sits in ``<package>/src/<package>/``, so ``config/`` is two levels up; in an
install space it is found through rospkg. Both are tried, in that order.
"""

from __future__ import annotations

import copy
import math
import os
from typing import Any, Mapping, Sequence

import yaml


class ConfigError(ValueError):
    """A configuration that cannot be used; the message names the offending key."""


_SOURCE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def package_config_path(package: str, filename: str) -> str:
    """The path of ``filename`` in ``package``'s config directory."""
    candidates = [
        os.path.join(os.path.dirname(_SOURCE_ROOT), package, "config", filename),
    ]
    try:
        import rospkg

        candidates.append(os.path.join(rospkg.RosPack().get_path(package), "config", filename))
    except Exception:  # rospkg missing, or the package is not on ROS_PACKAGE_PATH
        pass
    for path in candidates:
        if os.path.isfile(path):
            return path
    raise ConfigError(
        "cannot find {}/config/{} (looked in {})".format(package, filename, ", ".join(candidates))
    )


def load_yaml(path: str) -> dict[str, Any]:
    """A YAML mapping from ``path``, with a clear error for a missing or malformed file."""
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except OSError as error:
        raise ConfigError(f"cannot read configuration {path}: {error}") from error
    except yaml.YAMLError as error:
        raise ConfigError(f"configuration {path} is not valid YAML: {error}") from error
    if not isinstance(data, dict):
        raise ConfigError(f"configuration {path} must be a mapping, got {type(data).__name__!r}")
    return data


def merge(base: Mapping[str, Any], override: Mapping[str, Any] | None) -> dict[str, Any]:
    """``base`` with ``override`` merged in recursively; keys not in ``base`` are rejected."""
    result = copy.deepcopy(dict(base))
    for key, value in (override or {}).items():
        if key not in result:
            raise ConfigError(f"unknown configuration key {key!r} (known: {sorted(result)})")
        if isinstance(result[key], dict) and isinstance(value, Mapping):
            result[key] = merge(result[key], value)
        else:
            result[key] = copy.deepcopy(value)
    return result


def load_config(
    filename: str, path: str | None = None, override: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The package's ``filename`` (or the file at ``path``, merged over it) with ``override`` merged in.

    A user file need only hold the keys it changes.
    """
    config = load_yaml(package_config_path("acrl_lfd", filename))
    if path is not None:
        config = merge(config, load_yaml(path))
    return merge(config, override)


def number(value: Any, key: str, positive: bool = False, nonnegative: bool = False) -> float:
    """``value`` as a finite float, or a ConfigError naming ``key``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{key} must be a number, got {value!r}")
    result = float(value)
    if not math.isfinite(result):
        raise ConfigError(f"{key} must be finite, got {value!r}")
    if positive and not result > 0:
        raise ConfigError(f"{key} must be > 0, got {value!r}")
    if nonnegative and not result >= 0:
        raise ConfigError(f"{key} must be >= 0, got {value!r}")
    return result


def value_range(value: Any, key: str) -> list[float]:
    """A ``[lo, hi]`` pair with lo < hi."""
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != 2:
        raise ConfigError(f"{key} must be a [lo, hi] pair, got {value!r}")
    lo, hi = number(value[0], key + "[0]"), number(value[1], key + "[1]")
    if not hi > lo:
        raise ConfigError(f"{key}: hi ({hi!r}) must be greater than lo ({lo!r})")
    return [lo, hi]
