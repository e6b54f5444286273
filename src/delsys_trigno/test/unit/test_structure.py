"""The rooms of the package keep to their jobs: the client and the emulator never import each other."""

from __future__ import annotations

import ast
import os

import pytest

CORE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "src", "delsys_trigno")


def imported_modules(path: str) -> set:
    with open(path) as handle:
        tree = ast.parse(handle.read(), path)
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def modules_of(room: str) -> list:
    folder = os.path.join(CORE, room)
    return sorted(os.path.join(folder, name) for name in os.listdir(folder) if name.endswith(".py"))


@pytest.mark.parametrize(("room", "other"), [("client", "emulator"), ("emulator", "client")])
def test_a_room_never_imports_the_other(room: str, other: str) -> None:
    for path in modules_of(room):
        wrong = {m for m in imported_modules(path) if m.startswith(f"delsys_trigno.{other}")}
        assert not wrong, f"{os.path.basename(path)} of {room}/ imports {sorted(wrong)}"


def test_only_nodes_import_rospy() -> None:
    for room in ("", "client", "emulator"):
        for path in modules_of(room):
            assert not {m for m in imported_modules(path) if m.split(".")[0] == "rospy"}, path
