"""The rooms of myo_ros: the client and the emulator never import each other (a codec mistake must
not hide in both), and only the node modules import rospy."""

from __future__ import annotations

import ast
import pathlib

import pytest

CORE = pathlib.Path(__file__).resolve().parents[2] / "src" / "myo_ros"


def imported(paths) -> set[str]:
    names = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                names.add(node.module)
            elif isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
    return names


@pytest.mark.parametrize("room, forbidden", [
    ("client", ("myo_ros.emulator", "myo_ros.nodes", "myo_ros.config", "rospy")),
    ("emulator", ("myo_ros.client", "myo_ros.nodes", "myo_ros.config", "rospy")),
])
def test_rooms_keep_to_themselves(room: str, forbidden: tuple) -> None:
    names = imported((CORE / room).glob("*.py"))
    assert names, room
    assert sorted(n for n in names if n.startswith(forbidden)) == []


def test_only_nodes_import_rospy() -> None:
    outside = [p for p in CORE.rglob("*.py") if "nodes" not in p.parts]
    assert outside and "rospy" not in imported(outside)
