"""JSON-schema atoms that every package's configuration schema is built from, so a range means one thing.

Each is a Draft 7 subschema for ``bento_common.validation``; a ``message`` keyword words the problem
where the generic wording would not say what the value is for.
"""

from __future__ import annotations

NUMBER = {"type": "number"}
POSITIVE = {"type": "number", "exclusiveMinimum": 0}
NON_NEGATIVE = {"type": "number", "minimum": 0}
FRACTION = {"type": "number", "minimum": 0, "maximum": 1}
POSITIVE_INT = {"type": "integer", "minimum": 1}
NON_NEGATIVE_INT = {"type": "integer", "minimum": 0}
FLAG = {"type": "boolean"}
NAME = {"type": "string", "minLength": 1}
TOPIC = {"type": "string", "pattern": "^/", "message": "{value!r} is not an absolute topic name"}
RANGE = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 2,
         "message": "must be a [lo, hi] pair, got {value!r}"}
YAML_FILE = {"type": "string", "pattern": r"\.yaml$", "message": "{value!r} is not a .yaml file name"}

#: a port to connect to: 0 names no port
PORT = {"type": "integer", "minimum": 1, "maximum": 65535,
        "message": "{value!r} is not a TCP port number (1-65535)"}
#: a port to listen on: 0 asks the kernel for any free one (the server then says which it bound)
LISTEN_PORT = {"type": "integer", "minimum": 0, "maximum": 65535,
               "message": "{value!r} is not a TCP port number (0-65535, 0 = any free port)"}


def section(properties: dict, optional: tuple = ()) -> dict:
    """A mapping that holds exactly ``properties`` (all required but ``optional``)."""
    return {"type": "object", "additionalProperties": False, "properties": properties,
            "required": [k for k in properties if k not in optional]}
