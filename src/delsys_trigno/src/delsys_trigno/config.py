"""The package's shipped presets (config/*.yaml): the one home of every default setting.

The client's and the emulator's defaults are read from these files rather than repeated in code, so
a default changed in a preset is the default everywhere (the node, the Python API, the command line,
the tests). The directory is found beside the sources (devel space, a plain checkout) or in the
install space's share directory.
"""

from __future__ import annotations

import os

from bento_common.validation import ConfigError

PACKAGE = "delsys_trigno"
_HERE = os.path.dirname(os.path.abspath(__file__))
_CANDIDATES = (
    os.path.join(_HERE, "..", "..", "config"),  # beside the sources: <package>/src/<package>
    os.path.join(_HERE, "..", "..", "..", "..", "share", PACKAGE, "config"),  # installed: lib/python3/...
)


def preset_path(name: str) -> str:
    """The path of a shipped preset such as ``trigno.yaml``."""
    for directory in _CANDIDATES:
        path = os.path.normpath(os.path.join(directory, name))
        if os.path.isfile(path):
            return path
    raise ConfigError([f"the shipped preset {name} is not installed"], PACKAGE, "installation")
