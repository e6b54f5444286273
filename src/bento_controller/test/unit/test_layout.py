"""The rooms of the package: the driver and the emulator never import each other (a codec bug must
not hide in both), and the mapping needs neither."""

from __future__ import annotations

import ast
import pathlib

import pytest

CORE = pathlib.Path(__file__).resolve().parents[2] / "src" / "bento_controller"


def imported(room: str) -> set[str]:
    names = set()
    for path in (CORE / room).glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                names.add(node.module)
            elif isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
    return names


@pytest.mark.parametrize("room, forbidden", [
    ("driver", ("bento_controller.emulator", "bento_controller.mapping", "bento_controller.nodes")),
    ("emulator", ("bento_controller.driver", "bento_controller.mapping", "bento_controller.nodes")),
    ("mapping", ("bento_controller.driver", "bento_controller.emulator", "bento_controller.nodes")),
])
def test_rooms_keep_to_themselves(room: str, forbidden: tuple) -> None:
    names = imported(room)
    assert names, room
    assert sorted(n for n in names if n.startswith(forbidden)) == []
