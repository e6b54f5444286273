"""The structure of packages and their rooms, read from their source without running it.

Each package keeps its rooms apart (a driver and its emulator never import each other, so a codec
mistake cannot hide in both), and each checks that with a test built on ``room_violations``. Across
the workspace, every import of another package must be declared in package.xml and no two packages
may import each other, lazy imports included: a per-package test cannot see either, so one workspace
test reads them all with the functions below, and the limits on a core's shape and sizes with them.
"""

from __future__ import annotations

import ast
import os
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from typing import Iterable, Sequence


def imported_modules(path: str) -> set[str]:
    """Every module ``path`` imports; ``from a import b`` counts as ``a`` and as ``a.b``."""
    with open(path) as handle:
        tree = ast.parse(handle.read(), path)
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def room_modules(core: str, room: str) -> list[str]:
    """The Python files of ``room`` (a folder under the package's core; "" is the core's top level)."""
    folder = os.path.join(core, room)
    if room:
        return sorted(os.path.join(top, name) for top, _, files in os.walk(folder)
                      for name in files if name.endswith(".py"))
    return sorted(os.path.join(folder, name) for name in os.listdir(folder) if name.endswith(".py"))


def room_violations(core: str, room: str, forbidden: Iterable[str]) -> list[str]:
    """``file: module`` for each import in ``room`` of a module under one of the ``forbidden`` prefixes.

    An empty room is itself reported, so a renamed folder cannot make the check pass vacuously.
    """
    prefixes = tuple(forbidden)
    paths = room_modules(core, room)
    if not paths:
        return [f"{room or '(top level)'}: no modules found"]
    return [f"{os.path.relpath(path, core)}: {module}" for path in paths
            for module in sorted(imported_modules(path))
            if any(module == p or module.startswith(p + ".") for p in prefixes)]


def rospy_outside_nodes(core: str) -> list[str]:
    """Modules of the core outside a ``nodes/`` room that import rospy (only nodes may)."""
    found = []
    for top, _, files in os.walk(core):
        if "nodes" in os.path.relpath(top, core).split(os.sep):
            continue
        for name in files:
            path = os.path.join(top, name)
            if name.endswith(".py") and any(m.split(".")[0] == "rospy" for m in imported_modules(path)):
                found.append(os.path.relpath(path, core))
    return found


# -- the workspace: packages, what they declare and what they import ---------------------------------------

#: every package.xml dependency kind: a test's import is declared by test_depend as well as by depend
DEPEND_TAGS = ("depend", "build_depend", "build_export_depend", "exec_depend", "run_depend", "test_depend",
               "buildtool_depend", "doc_depend")
#: folders of a package that hold tests (their functions are held to the limit, their size is not)
TEST_FOLDERS = ("test", "unit", "bench", "rostest")
#: folders never read (build output, caches)
SKIPPED_FOLDERS = ("build", "devel", "install", "__pycache__")
#: the rooms a core's ``def main`` may live in
MAIN_ROOMS = ("cli", "nodes")

MAX_TOP_LEVEL_MODULES = 8
MAX_MODULE_LINES = 500
MAX_CLASS_LINES = 400
MAX_FUNCTION_LINES = 80


@dataclass(frozen=True)
class Package:
    """One catkin package of the workspace as its package.xml and its source folders say."""

    name: str
    path: str
    depends: frozenset
    python: tuple  # the Python packages it provides (folders under its src/)

    @property
    def cores(self) -> list[str]:
        return [os.path.join(self.path, "src", name) for name in self.python]


def read_package(path: str) -> Package:
    root = ElementTree.parse(os.path.join(path, "package.xml")).getroot()
    depends = frozenset((e.text or "").strip() for tag in DEPEND_TAGS for e in root.iter(tag))
    src = os.path.join(path, "src")
    python = tuple(sorted(name for name in (os.listdir(src) if os.path.isdir(src) else [])
                          if os.path.isfile(os.path.join(src, name, "__init__.py"))))
    return Package(root.findtext("name").strip(), path, depends, python)


def workspace_packages(folders: Iterable[str]) -> list[Package]:
    """The packages in ``folders``: each folder is a package, or holds packages one level down."""
    found = []
    for folder in folders:
        if os.path.isfile(os.path.join(folder, "package.xml")):
            found.append(read_package(folder))
            continue
        for name in sorted(os.listdir(folder)):
            if os.path.isfile(os.path.join(folder, name, "package.xml")):
                found.append(read_package(os.path.join(folder, name)))
    return found


def is_python_file(path: str) -> bool:
    """A .py file, or an executable script without a suffix whose first line names python."""
    if path.endswith(".py"):
        return True
    if os.path.splitext(path)[1] or not os.path.isfile(path):
        return False
    try:
        with open(path, "rb") as handle:
            first = handle.readline()
    except OSError:
        return False
    return first.startswith(b"#!") and b"python" in first


def package_files(package: Package) -> list[str]:
    """Every Python file of the package: its core, its scripts and nodes, its tests."""
    files = []
    for top, folders, names in os.walk(package.path):
        folders[:] = sorted(f for f in folders if f not in SKIPPED_FOLDERS and not f.startswith("."))
        files.extend(os.path.join(top, n) for n in sorted(names) if is_python_file(os.path.join(top, n)))
    return files


def is_test_file(package: Package, path: str) -> bool:
    parts = os.path.relpath(path, package.path).split(os.sep)
    return any(part in TEST_FOLDERS for part in parts[:-1]) or parts[-1].startswith(("test_", "conftest"))


def _owners(packages: Sequence[Package]) -> dict:
    return {module: package.name for package in packages for module in package.python}


def package_imports(packages: Sequence[Package], tests: bool = True) -> dict:
    """``{package: {other package: [file: module, ...]}}``: every import of another workspace package,
    lazy ones inside functions included; ``tests=False`` leaves the package's tests out."""
    owners = _owners(packages)
    found: dict = {}
    for package in packages:
        uses = found.setdefault(package.name, {})
        for path in package_files(package):
            if not tests and is_test_file(package, path):
                continue
            for module in sorted(imported_modules(path)):
                other = owners.get(module.split(".")[0])
                if other and other != package.name:
                    uses.setdefault(other, []).append(f"{os.path.relpath(path, package.path)}: {module}")
    return found


def undeclared_imports(packages: Sequence[Package]) -> list[str]:
    """``package: file: module (other is not in package.xml)`` for each import not declared."""
    declared = {p.name: p.depends for p in packages}
    return [f"{name}: {where} ({other} is not in package.xml)"
            for name, uses in package_imports(packages).items() for other, places in sorted(uses.items())
            if other not in declared[name] for where in places]


def import_cycles(packages: Sequence[Package]) -> list[str]:
    """Each cycle of imports between packages (tests left out: a test may use what consumes its package),
    as ``a -> b -> a``, each cycle once."""
    graph = {name: sorted(uses) for name, uses in package_imports(packages, tests=False).items()}
    cycles: set = set()

    def walk(node: str, path: list) -> None:
        for nxt in graph.get(node, []):
            if nxt in path:
                cycle = path[path.index(nxt):]
                start = cycle.index(min(cycle))
                cycles.add(tuple(cycle[start:] + cycle[:start]))
            elif len(path) <= len(graph):
                walk(nxt, [*path, nxt])

    for name in sorted(graph):
        walk(name, [name])
    return [" -> ".join([*cycle, cycle[0]]) for cycle in sorted(cycles)]


# -- one package's core: its top level, its mains, its command-line stubs ----------------------------------


def top_level_modules(core: str) -> list[str]:
    """The base modules at the top of a core (rooms are folders; ``__init__`` is not a module of its own)."""
    return sorted(n for n in os.listdir(core) if n.endswith(".py") and n != "__init__.py")


def crowded_top_levels(package: Package, limit: int = MAX_TOP_LEVEL_MODULES) -> list[str]:
    return [f"{os.path.relpath(core, package.path)}: {len(mods)} modules at the top level "
            f"({', '.join(mods)}), at most {limit}"
            for core in package.cores for mods in [top_level_modules(core)] if len(mods) > limit]


def defines_main(path: str) -> bool:
    with open(path) as handle:
        tree = ast.parse(handle.read(), path)
    return any(isinstance(node, ast.FunctionDef) and node.name == "main" for node in tree.body)


def mains_outside_rooms(package: Package) -> list[str]:
    """Core modules outside ``cli/`` and ``nodes/`` that define ``main`` (a command belongs in cli/)."""
    found = []
    for core in package.cores:
        for path in room_modules(core, "") + [p for room in _rooms(core) if room not in MAIN_ROOMS
                                                 for p in room_modules(core, room)]:
            if defines_main(path):
                found.append(os.path.relpath(path, package.path))
    return found


def _rooms(core: str) -> list[str]:
    return sorted(n for n in os.listdir(core)
                  if os.path.isdir(os.path.join(core, n)) and n not in SKIPPED_FOLDERS)


def clis_without_stub(package: Package) -> list[str]:
    """Modules of a core's ``cli/`` that no script in ``scripts/`` or ``nodes/`` imports."""
    stubs = [os.path.join(package.path, folder, name) for folder in ("scripts", "nodes")
             if os.path.isdir(os.path.join(package.path, folder))
             for name in sorted(os.listdir(os.path.join(package.path, folder)))]
    imported = set().union(*(imported_modules(s) for s in stubs if is_python_file(s))) if stubs else set()
    missing = []
    for module, core in ((m, c) for m in package.python for c in [os.path.join(package.path, "src", m)]):
        folder = os.path.join(core, "cli")
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            if name.endswith(".py") and name != "__init__.py":
                dotted = f"{module}.cli.{name[:-3]}"
                if dotted not in imported:
                    missing.append(f"{os.path.relpath(os.path.join(folder, name), package.path)}: "
                                   f"no script in scripts/ or nodes/ imports {dotted}")
    return missing


# -- sizes -------------------------------------------------------------------------------------------------


def oversized(path: str, test: bool = False) -> list[str]:
    """What in ``path`` is over the limits: the module, a class, a function (a test: only the last)."""
    with open(path) as handle:
        text = handle.read()
    tree = ast.parse(text, path)
    found = []
    lines = len(text.splitlines())
    if not test and lines > MAX_MODULE_LINES:
        found.append(f"{lines} lines, at most {MAX_MODULE_LINES}")
    for node in ast.walk(tree):
        if isinstance(node, ast.ClassDef) and not test and _span(node) > MAX_CLASS_LINES:
            found.append(f"class {node.name}: {_span(node)} lines, at most {MAX_CLASS_LINES}")
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and _span(node) > MAX_FUNCTION_LINES:
            found.append(f"{node.name}(): {_span(node)} lines, at most {MAX_FUNCTION_LINES}")
    return found


def _span(node: ast.AST) -> int:
    """Lines from a definition's ``def``/``class`` line to its last one."""
    return node.end_lineno - node.lineno + 1  # type: ignore[attr-defined]


def oversized_in(package: Package) -> list[str]:
    return [f"{os.path.relpath(path, package.path)}: {problem}" for path in package_files(package)
            for problem in oversized(path, is_test_file(package, path))]
