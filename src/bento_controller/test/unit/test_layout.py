"""The rooms of the package: the driver and the emulator never import each other (a codec bug must
not hide in both)."""

from __future__ import annotations

import pathlib

import pytest

from bento_common.layout import room_violations, rospy_outside_nodes

CORE = str(pathlib.Path(__file__).resolve().parents[2] / "src" / "bento_controller")


@pytest.mark.parametrize("room, forbidden", [
    ("driver", ("bento_controller.emulator", "bento_controller.nodes")),
    ("emulator", ("bento_controller.driver", "bento_controller.nodes")),
])
def test_rooms_keep_to_themselves(room: str, forbidden: tuple) -> None:
    assert room_violations(CORE, room, forbidden) == []


def test_only_nodes_import_rospy() -> None:
    assert rospy_outside_nodes(CORE) == []
