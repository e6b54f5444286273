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


#: the checks of one package's shape: what each holds the package to, and the check
SHAPE_CHECKS = {
    "top_level": ("a core's top level holds at most 8 base modules besides its rooms",
                  layout.crowded_top_levels),
    "mains": ("main is defined only in cli/ and nodes/", layout.mains_outside_rooms),
    "scripts": ("every command in cli/ has its script in scripts/ or nodes/", layout.clis_without_stub),
    "sizes": ("no module over 500 lines, class over 400, function over 80 (tests: functions only)",
              layout.oversized_in),
}


@pytest.mark.parametrize("rule", sorted(SHAPE_CHECKS))
@pytest.mark.parametrize("name", sorted(BY_NAME))
def test_each_package_keeps_to_the_shape_of_a_package(name, rule):
    what, check = SHAPE_CHECKS[rule]
    problems = check(BY_NAME[name])
    assert not problems, f"{what}:\n" + "\n".join(problems)
