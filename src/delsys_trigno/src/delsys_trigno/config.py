"""The package's shipped presets (config/*.yaml), the one home of every default setting, and the
settings the client and the emulator share.

The client's and the emulator's defaults are read from these files rather than repeated in code, so
a default changed in a preset is the default everywhere (the node, the Python API, the command line,
the tests). The directory is found beside the sources (devel space, a plain checkout) or in the
install space's share directory.

Both sides name the base station by a host and a TCP port per channel (command, then one per data
stream); each extends :func:`connection_schema` with its own settings. The port ranges differ on
purpose: the client connects, so its ports are 1-65535; the emulator listens, and 0 asks for any free
port (it then publishes the ports it bound, which the client is given instead).
"""

from __future__ import annotations

import os

from bento_common.validation import LISTEN_PORT, NAME, PORT, ConfigError
from delsys_trigno.protocol import SENSOR_COUNT, STREAMS

PACKAGE = "delsys_trigno"
SENSOR_NUMBER = {"type": "integer", "minimum": 1, "maximum": SENSOR_COUNT,
                 "message": f"{{value!r}} is not a sensor number (1-{SENSOR_COUNT})"}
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


def connection_schema(listening: bool) -> dict:
    """The schema properties of the host and the ports, for the side that listens or the one that connects."""
    port = LISTEN_PORT if listening else PORT
    return {"host": NAME, "command_port": port, **{f"{name}_port": port for name in STREAMS}}
