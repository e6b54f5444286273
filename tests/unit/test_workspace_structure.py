"""The workspace's structure, read from every package's source: what a per-package test cannot see.

Every import of another workspace package (lazy ones inside functions too) is declared in package.xml,
and no two packages import each other round a cycle (drivers and emulators never depend on what
consumes them). Each core's top level holds a few base modules and its rooms; commands live in cli/
with a script each, node mains in nodes/; and no module, class or function outgrows the limits.
"""

from __future__ import annotations

import os

import pytest

from bento_common import layout

WORKSPACE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PACKAGES = layout.workspace_packages([os.path.join(WORKSPACE, "src"), os.path.join(WORKSPACE, "tests")])
BY_NAME = {p.name: p for p in PACKAGES}


def test_the_workspace_packages_are_found():
    assert {"bento_common", "bento_controller", "delsys_trigno", "myo_ros", "cyberglove", "acrl_lfd",
            "bento_lfd_tests"} <= set(BY_NAME)


def test_every_import_of_another_package_is_declared():
    problems = layout.undeclared_imports(PACKAGES)
    assert not problems, "\n".join(problems)


def test_no_import_cycle_between_packages():
    problems = layout.import_cycles(PACKAGES)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", sorted(BY_NAME))
def test_each_core_holds_a_few_base_modules_and_its_rooms(name):
    problems = layout.crowded_top_levels(BY_NAME[name])
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", sorted(BY_NAME))
def test_main_is_defined_only_in_cli_and_nodes(name):
    problems = layout.mains_outside_rooms(BY_NAME[name])
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", sorted(BY_NAME))
def test_every_command_has_its_script(name):
    problems = layout.clis_without_stub(BY_NAME[name])
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", sorted(BY_NAME))
def test_no_module_class_or_function_over_the_limits(name):
    problems = layout.oversized_in(BY_NAME[name])
    assert not problems, "\n".join(problems)
