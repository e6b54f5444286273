"""What a package's rooms import, read from their source without running it.

Each package keeps its rooms apart (a driver and its emulator never import each other, so a codec
mistake cannot hide in both), and each checks that with a test built on ``room_violations``.
"""

from __future__ import annotations

import ast
import os
from typing import Iterable


def imported_modules(path: str) -> set[str]:
    """Every module ``path`` imports; ``from a import b`` counts as ``a`` and as ``a.b``."""
    with open(path) as handle:
        tree = ast.parse(handle.read(), path)
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def room_modules(core: str, room: str) -> list[str]:
    """The Python files of ``room`` (a folder under the package's core; "" is the core's top level)."""
    folder = os.path.join(core, room)
    if room:
        return sorted(os.path.join(top, name) for top, _, files in os.walk(folder)
                      for name in files if name.endswith(".py"))
    return sorted(os.path.join(folder, name) for name in os.listdir(folder) if name.endswith(".py"))


def room_violations(core: str, room: str, forbidden: Iterable[str]) -> list[str]:
    """``file: module`` for each import in ``room`` of a module under one of the ``forbidden`` prefixes.

    An empty room is itself reported, so a renamed folder cannot make the check pass vacuously.
    """
    prefixes = tuple(forbidden)
    paths = room_modules(core, room)
    if not paths:
        return [f"{room or '(top level)'}: no modules found"]
    return [f"{os.path.relpath(path, core)}: {module}" for path in paths
            for module in sorted(imported_modules(path))
            if any(module == p or module.startswith(p + ".") for p in prefixes)]


def rospy_outside_nodes(core: str) -> list[str]:
    """Modules of the core outside a ``nodes/`` room that import rospy (only nodes may)."""
    found = []
    for top, _, files in os.walk(core):
        if "nodes" in os.path.relpath(top, core).split(os.sep):
            continue
        for name in files:
            path = os.path.join(top, name)
            if name.endswith(".py") and any(m.split(".")[0] == "rospy" for m in imported_modules(path)):
                found.append(os.path.relpath(path, core))
    return found
