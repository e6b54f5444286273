"""The rooms of the package: the mapping maths and the command-line check know nothing of ROS nodes,
and only the nodes import rospy."""

from __future__ import annotations

import pathlib

import pytest

from bento_common.layout import room_violations, rospy_outside_nodes

CORE = str(pathlib.Path(__file__).resolve().parents[2] / "src" / "bento_teleop")


@pytest.mark.parametrize("room, forbidden", [
    ("mapping", ("bento_teleop.nodes", "bento_teleop.cli", "bento_controller.driver",
                 "bento_controller.emulator")),
    ("cli", ("bento_teleop.nodes",)),
])
def test_rooms_keep_to_themselves(room: str, forbidden: tuple) -> None:
    assert room_violations(CORE, room, forbidden) == []


def test_only_nodes_import_rospy() -> None:
    assert rospy_outside_nodes(CORE) == []
