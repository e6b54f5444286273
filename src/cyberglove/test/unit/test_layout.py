"""The rooms of cyberglove: the glove emulator and the reader never import each other (a codec
mistake must not hide in both), the bridge does not need the emulator, no room needs a command line,
and only nodes import rospy."""

from __future__ import annotations

import pathlib

import pytest

from bento_common.layout import room_violations, rospy_outside_nodes

CORE = str(pathlib.Path(__file__).resolve().parents[2] / "src" / "cyberglove")


@pytest.mark.parametrize("room, forbidden", [
    ("glove", ("cyberglove.emulator", "cyberglove.bridge", "cyberglove.nodes", "cyberglove.cli")),
    ("bridge", ("cyberglove.emulator", "cyberglove.nodes", "cyberglove.cli")),
    ("emulator", ("cyberglove.glove", "cyberglove.bridge", "cyberglove.nodes", "cyberglove.cli")),
    ("cli", ("cyberglove.nodes",)),
])
def test_rooms_keep_to_themselves(room: str, forbidden: tuple) -> None:
    assert room_violations(CORE, room, forbidden) == []


def test_only_nodes_import_rospy() -> None:
    assert rospy_outside_nodes(CORE) == []
