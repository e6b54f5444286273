"""The rooms of acrl_lfd stand in layers, so each can be read, tested and changed without the ones above it.

The learning core needs nothing of the pipeline; the agent's step needs only the learning core; training
runs without ROS, the live runtime or the virtual subject; the live runtime never reaches into training
or the experiments; scoring and the studies stay off the nodes; the vision side needs nothing of the
camera emulator its tests check it against; only nodes import rospy; only cli/ and nodes/ have a main.
"""

from __future__ import annotations

import ast
import os
import pathlib

import pytest

from bento_common.layout import room_modules, room_violations, rospy_outside_nodes

PACKAGE = pathlib.Path(__file__).resolve().parents[2]
CORE = str(PACKAGE / "src" / "acrl_lfd")

ROOMS = ("learning", "agent", "demonstrations", "training", "runtime", "scoring", "experiments", "study",
         "prediction", "vision", "subject", "emulator", "nodes", "cli")


def _under(*rooms: str) -> tuple:
    return tuple(f"acrl_lfd.{room}" for room in rooms)


PIPELINE = ("agent", "demonstrations", "training", "runtime", "scoring", "experiments", "study", "cli")
SIMULATION = ("subject", "emulator")


@pytest.mark.parametrize("room, forbidden", [
    ("learning", _under(*PIPELINE, *SIMULATION, "prediction", "vision", "nodes")),
    ("agent", _under(*[r for r in PIPELINE if r != "agent"], *SIMULATION, "prediction", "vision", "nodes")),
    ("demonstrations", _under("training", "runtime", "scoring", "experiments", "study", "cli", *SIMULATION,
                              "prediction", "vision", "nodes")),
    ("training", _under("runtime", "scoring", "experiments", "study", "cli", *SIMULATION, "prediction",
                        "vision", "nodes")),
    ("runtime", _under("training", "scoring", "experiments", "study", "cli", *SIMULATION, "prediction",
                       "vision", "nodes")),
    ("scoring", _under("runtime", "experiments", "study", "cli", *SIMULATION, "prediction", "vision",
                       "nodes")),
    ("experiments", _under("runtime", "study", "cli", "prediction", "vision", "nodes")),
    ("study", _under("runtime", "experiments", "cli", *SIMULATION, "prediction", "vision", "nodes")),
    ("prediction", _under("training", "runtime", "experiments", "study", "cli", *SIMULATION, "vision",
                          "nodes")),
    ("vision", _under(*PIPELINE, *SIMULATION, "prediction", "nodes")),
    ("emulator", _under(*PIPELINE, "subject", "prediction", "vision", "nodes")),
    ("subject", _under("training", "runtime", "scoring", "experiments", "study", "cli", "prediction",
                       "nodes")),
    ("cli", _under("nodes")),
    ("", _under(*[r for r in ROOMS if r != "learning"])),  # the schemas read the learners' optional keys
])
def test_rooms_keep_to_themselves(room: str, forbidden: tuple) -> None:
    assert room_violations(CORE, room, forbidden) == []


def test_the_top_level_holds_only_base_modules_and_rooms() -> None:
    modules = [name for name in os.listdir(CORE) if name.endswith(".py") and name != "__init__.py"]
    folders = sorted(name for name in os.listdir(CORE)
                     if os.path.isdir(os.path.join(CORE, name)) and name != "__pycache__")
    assert len(modules) <= 8, sorted(modules)
    assert folders == sorted(ROOMS)


def _has_main(path: str) -> bool:
    with open(path) as handle:
        tree = ast.parse(handle.read(), path)
    return any(isinstance(node, ast.FunctionDef) and node.name == "main" for node in tree.body)


def test_main_lives_only_in_cli_and_nodes() -> None:
    found = [os.path.relpath(path, CORE) for room in ROOMS if room not in ("cli", "nodes")
             for path in room_modules(CORE, room) if _has_main(path)]
    found += [os.path.relpath(path, CORE) for path in room_modules(CORE, "") if _has_main(path)]
    assert found == []


def test_every_command_has_its_script_and_every_script_its_command() -> None:
    commands = {os.path.basename(path)[:-3] for path in room_modules(CORE, "cli")
                if _has_main(path)}
    scripts = {name for name in os.listdir(PACKAGE / "scripts")}
    assert commands == scripts
    cmake = (PACKAGE / "CMakeLists.txt").read_text()
    assert [name for name in sorted(scripts) if f"scripts/{name}" not in cmake] == []
    for name in sorted(scripts):
        assert f"from acrl_lfd.cli.{name} import main" in (PACKAGE / "scripts" / name).read_text()


def test_only_nodes_import_rospy() -> None:
    assert rospy_outside_nodes(CORE) == []
