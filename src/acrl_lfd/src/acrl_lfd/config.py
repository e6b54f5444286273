"""Finding and loading the pipeline's YAML configuration (config/lfd.yaml, config/subject.yaml), checked.

Configuration files live in each package's ``config/`` directory. In a source checkout or a catkin devel
space the Python package sits in ``<package>/src/<package>/``, so ``config/`` is two levels up; in an
install space it is found through rospkg. Both are tried, in that order.

A user file given with ``--config`` holds only the keys it changes; it is merged over the package's file
and the result is checked against the file's schema (:mod:`acrl_lfd.schemas`) by
``bento_common.validation``, so every problem is reported at once, naming the file and the key.
"""

from __future__ import annotations

import copy
import os
from typing import Any, Mapping

from acrl_lfd.schemas import FILES
from bento_common.validation import ConfigError, check, read_yaml_mapping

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
    raise ConfigError([f"no such file (looked in {', '.join(candidates)})"], f"{package}/config/{filename}")


def merge(base: Mapping[str, Any], override: Mapping[str, Any] | None) -> dict[str, Any]:
    """``base`` with ``override`` merged in recursively (mappings key by key, anything else replaced).

    Keys that ``base`` does not have are kept, so that the schema reports them as unknown together with
    every other problem of the file.
    """
    result = copy.deepcopy(dict(base))
    for key, value in (override or {}).items():
        if isinstance(result.get(key), dict) and isinstance(value, Mapping):
            result[key] = merge(result[key], value)
        else:
            result[key] = copy.deepcopy(value)
    return result


def check_config(filename: str, config: Mapping[str, Any], source: str | None = None) -> None:
    """Raise a ConfigError listing every problem of ``config`` as the package's ``filename``."""
    schema, rules = FILES[filename]
    check(config, schema, rules, source=source or filename)


def load_config(
    filename: str, path: str | None = None, override: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The package's ``filename`` (or the file at ``path``, merged over it) with ``override`` merged in.

    The result is checked; a ConfigError names the file(s), each offending key and what is wrong with it.
    """
    default = package_config_path("acrl_lfd", filename)
    config = read_yaml_mapping(default)
    source = default
    if path is not None:
        config = merge(config, read_yaml_mapping(path))
        source = f"{path} (merged over {default})"
    if override:
        source += " with the command line's options"
        config = merge(config, override)
    check_config(filename, config, source)
    return config
