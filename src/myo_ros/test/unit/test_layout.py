"""The rooms of myo_ros: the client and the emulator never import each other (a codec mistake must
not hide in both), and only the node modules import rospy."""

from __future__ import annotations

import pathlib

import pytest

from bento_common.layout import room_violations, rospy_outside_nodes

CORE = str(pathlib.Path(__file__).resolve().parents[2] / "src" / "myo_ros")


@pytest.mark.parametrize("room, forbidden", [
    ("client", ("myo_ros.emulator", "myo_ros.nodes", "myo_ros.config", "myo_ros.cli")),
    ("emulator", ("myo_ros.client", "myo_ros.nodes", "myo_ros.config", "myo_ros.cli")),
    ("cli", ("myo_ros.client", "myo_ros.nodes")),
])
def test_rooms_keep_to_themselves(room: str, forbidden: tuple) -> None:
    assert room_violations(CORE, room, forbidden) == []


def test_only_nodes_import_rospy() -> None:
    assert rospy_outside_nodes(CORE) == []
