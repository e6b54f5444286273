"""The rooms of the package keep to their jobs: the client and the emulator never import each other,
nor the command line."""

from __future__ import annotations

import os

import pytest

from bento_common.layout import room_violations, rospy_outside_nodes

CORE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "src", "delsys_trigno")


@pytest.mark.parametrize(("room", "other"), [("client", "emulator"), ("emulator", "client")])
def test_a_room_never_imports_the_other(room: str, other: str) -> None:
    forbidden = [f"delsys_trigno.{other}", "delsys_trigno.nodes", "delsys_trigno.cli"]
    assert room_violations(CORE, room, forbidden) == []


def test_the_emulators_command_line_uses_the_emulator_only() -> None:
    assert room_violations(CORE, "cli", ["delsys_trigno.client", "delsys_trigno.nodes"]) == []


def test_only_nodes_import_rospy() -> None:
    assert rospy_outside_nodes(CORE) == []
