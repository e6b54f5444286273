"""Configuration validation for every package of the stack: one way to say what a file must hold.

A configuration is checked in two passes that report together: a JSON Schema (Draft 7) says the
structure, the types and the ranges; small Python rules say what a schema cannot (``min`` below
``max``, an id used twice). Every problem is reported at once, in the order of the file, each naming
the file and the key, so a bad file is fixed in one pass.

jsonschema is packaged by Debian bookworm (4.10) and by Ubuntu 20.04 for ROS Noetic (3.2). Only
Draft 7 features that both versions share are used, and the messages are worded here rather than
taken from the library, so they read the same on both. A subschema may carry its own wording in a
``message`` keyword (``{value!r}`` is the offending value); jsonschema ignores unknown keywords.
Non-finite numbers (``.nan``, ``.inf`` in YAML) are refused everywhere: no setting of this stack
means "infinite".

Every package builds its schemas from the atoms at the end of this module (``POSITIVE``, ``PORT``, ...),
so a range means one thing everywhere.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence, Tuple, Union

import jsonschema
import yaml

Path = Tuple[Union[str, int], ...]


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a configuration, at ``path`` (keys and list indices from the root)."""

    path: Path
    message: str


Rule = Callable[[Any], Iterable[Problem]]


class ConfigError(ValueError):
    """A configuration that cannot be used; ``problems`` lists every reason, in the order of the file."""

    def __init__(self, problems: Sequence[str] | str, source: str | None = None,
                 what: str = "configuration"):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        self.source = source
        head = f"invalid {what}" + (f" {source}" if source else "")
        super().__init__(head + ":\n  " + "\n  ".join(self.problems))


def read_yaml_mapping(path: str | os.PathLike, what: str = "configuration") -> dict:
    """The mapping in a YAML file; a missing, unreadable or malformed file is a ConfigError naming it."""
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except OSError as error:
        raise ConfigError([f"cannot read it: {error.strerror}"], str(path), what) from error
    except yaml.YAMLError as error:
        raise ConfigError([f"not valid YAML: {error}"], str(path), what) from error
    if not isinstance(data, dict):
        raise ConfigError([f"must be a mapping, got {type(data).__name__}"], str(path), what)
    return data


def validate(data: Any, schema: Mapping[str, Any], rules: Sequence[Rule] = ()) -> list[str]:
    """Every problem of ``data`` against ``schema`` and ``rules``, worded and in document order.

    Rules run even where the schema found problems (a duplicate id is still reported when the other
    joint with that id has an error of its own), so they must not assume the types the schema checks.
    """
    problems = list(schema_problems(data, schema))
    for rule in rules:
        problems.extend(rule(data))
    problems.extend(_non_finite(data, ()))
    unique: dict[tuple, Problem] = {}
    for problem in problems:
        unique.setdefault((problem.path, problem.message), problem)
    ordered = sorted(unique.values(), key=lambda p: document_position(data, p.path))
    return [format_problem(data, p) for p in ordered]


def check(data: Any, schema: Mapping[str, Any], rules: Sequence[Rule] = (), source: str | None = None,
          what: str = "configuration") -> None:
    """Raise a ConfigError listing every problem of ``data``; return quietly when there is none."""
    problems = validate(data, schema, rules)
    if problems:
        raise ConfigError(problems, source, what)


def schema_problems(data: Any, schema: Mapping[str, Any]) -> Iterator[Problem]:
    """The schema's findings as Problems, one per missing or unknown key."""
    validator = jsonschema.Draft7Validator(schema)
    for error in validator.iter_errors(data):
        yield from _problems_of(error)


def _problems_of(error: Any) -> Iterator[Problem]:
    path: Path = tuple(error.absolute_path)
    kind, expected, value = error.validator, error.validator_value, error.instance
    own = error.schema.get("message") if isinstance(error.schema, Mapping) else None
    if kind == "required":
        for key in expected:
            if isinstance(value, Mapping) and key not in value:
                yield Problem((*path, key), "missing")
        return
    if kind == "additionalProperties" and isinstance(value, Mapping):
        known = set(error.schema.get("properties", {}))
        renamed = error.schema.get("renamed", {})
        for key in value:
            if key in renamed:
                yield Problem((*path, key), f"unknown key: it is called {renamed[key]!r} now")
            elif key not in known:
                yield Problem((*path, key), "unknown key")
        return
    if own:
        yield Problem(path, own.format(value=value))
        return
    yield Problem(path, _wording(kind, expected, value) or error.message)


_TYPE_NAMES = {"integer": "an integer", "number": "a number", "string": "a string",
               "boolean": "true or false", "array": "a list", "object": "a mapping", "null": "null"}


def _type_wording(expected: Any, value: Any) -> str:
    names = [expected] if isinstance(expected, str) else list(expected)
    return f"must be {' or '.join(_TYPE_NAMES.get(n, n) for n in names)}, got {value!r}"


def _length_wording(expected: Any, value: Any) -> str:
    return "must not be empty" if expected == 1 else f"must be at least {expected} characters long"


# A validator's wording from its expected value and the value found; a kind not here keeps jsonschema's.
_WORDINGS: dict[str, Callable[[Any, Any], str]] = {
    "type": _type_wording,
    "enum": lambda expected, value: f"{value!r} is not one of {', '.join(repr(e) for e in expected)}",
    "const": lambda expected, value: f"must be {expected!r}, got {value!r}",
    "minimum": lambda expected, value: f"must be at least {expected}, got {value!r}",
    "maximum": lambda expected, value: f"must be at most {expected}, got {value!r}",
    "exclusiveMinimum": lambda expected, value: f"must be above {expected}, got {value!r}",
    "exclusiveMaximum": lambda expected, value: f"must be below {expected}, got {value!r}",
    "multipleOf": lambda expected, value: f"must be a multiple of {expected}, got {value!r}",
    "minItems": lambda expected, value: f"must have at least {expected} entries, got {len(value)}",
    "maxItems": lambda expected, value: f"must have at most {expected} entries, got {len(value)}",
    "minLength": _length_wording,
    "pattern": lambda expected, value: f"{value!r} does not match {expected!r}",
    "uniqueItems": lambda expected, value: "must not repeat an entry",
}


def _wording(kind: str, expected: Any, value: Any) -> str | None:
    word = _WORDINGS.get(kind)
    return word(expected, value) if word is not None else None


def _non_finite(data: Any, path: Path) -> Iterator[Problem]:
    if isinstance(data, float) and not math.isfinite(data):
        yield Problem(path, f"must be a finite number, got {data!r}")
    elif isinstance(data, Mapping):
        for key, value in data.items():
            yield from _non_finite(value, (*path, key))
    elif isinstance(data, (list, tuple)):
        for index, value in enumerate(data):
            yield from _non_finite(value, (*path, index))


def document_position(data: Any, path: Path) -> tuple:
    """A sort key that puts ``path`` where it stands in the file; a missing key sorts after its siblings."""
    key: list[int] = []
    node = data
    for step in path:
        if isinstance(node, Mapping):
            keys = list(node)
            key.append(keys.index(step) if step in node else len(keys))
            node = node.get(step)
        elif isinstance(node, (list, tuple)) and isinstance(step, int) and 0 <= step < len(node):
            key.append(step)
            node = node[step]
        else:
            key.append(1 << 30)
            node = None
    return tuple(key)


def describe(data: Any, path: Path) -> str:
    """``joints[2] (wrist_rotation).min``: list entries that have a name are shown with it."""
    text = ""
    node = data
    for step in path:
        if isinstance(step, int):
            text += f"[{step}]"
            node = node[step] if isinstance(node, (list, tuple)) and 0 <= step < len(node) else None
            name = node.get("name") if isinstance(node, Mapping) else None
            if isinstance(name, str) and name:
                text += f" ({name})"
        else:
            text += ("." if text else "") + str(step)
            node = node.get(step) if isinstance(node, Mapping) else None
    return text or "(top level)"


def format_problem(data: Any, problem: Problem) -> str:
    return f"{describe(data, problem.path)}: {problem.message}"


# -- schema atoms -------------------------------------------------------------------------------------------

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


def section(properties: dict, optional: tuple = (), renamed: Mapping[str, str] | None = None) -> dict:
    """A mapping that holds exactly ``properties`` (all required but ``optional``).

    ``renamed`` maps a key's earlier name to its name now, so a file written before the rename is refused
    with the new name rather than only "unknown key"."""
    schema = {"type": "object", "additionalProperties": False, "properties": properties,
              "required": [k for k in properties if k not in optional]}
    if renamed:
        schema["renamed"] = dict(renamed)
    return schema
