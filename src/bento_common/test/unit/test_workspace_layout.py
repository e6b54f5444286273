"""Each workspace check on a small tree: it passes on a tidy one and names what is wrong in an untidy one."""

from __future__ import annotations

import pytest

from bento_common.layout import (
    clis_without_stub,
    crowded_top_levels,
    import_cycles,
    mains_outside_rooms,
    oversized,
    oversized_in,
    undeclared_imports,
    workspace_packages,
)

PACKAGE_XML = """<?xml version="1.0"?>
<package format="3">
  <name>{name}</name>
  <buildtool_depend>catkin</buildtool_depend>
{depends}</package>
"""


def write(path, text: str = "") -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def package(root, name: str, depends: dict | None = None, files: dict | None = None) -> None:
    lines = "".join(f"  <{kind}>{dep}</{kind}>\n" for dep, kind in (depends or {}).items())
    write(root / name / "package.xml", PACKAGE_XML.format(name=name, depends=lines))
    write(root / name / "src" / name / "__init__.py")
    for relative, text in (files or {}).items():
        write(root / name / relative, text)


def test_every_import_of_another_package_must_be_declared_of_any_kind(tmp_path):
    package(tmp_path, "driver")
    package(tmp_path, "consumer", {"driver": "test_depend"}, {
        "src/consumer/use.py": "def later():\n    from driver.codec import decode\n",
        "test/test_use.py": "import driver\n",
    })
    package(tmp_path, "other", {}, {"nodes/node": "#!/usr/bin/env python3\nimport consumer.use\n"})
    packages = workspace_packages([str(tmp_path)])
    assert undeclared_imports(packages) == [
        "other: nodes/node: consumer.use (consumer is not in package.xml)"]
    assert [p.name for p in packages] == ["consumer", "driver", "other"]


def test_a_cycle_is_found_through_a_lazy_import_but_not_through_a_test(tmp_path):
    package(tmp_path, "glove", {"learner": "exec_depend"},
            {"src/glove/hand.py": "def subject():\n    import learner.subject\n"})
    package(tmp_path, "learner", {"glove": "depend"}, {"src/learner/subject.py": "from glove import hand\n"})
    package(tmp_path, "arm", {"learner": "test_depend"}, {"test/test_arm.py": "import learner\n"})
    package(tmp_path, "loop", {"arm": "depend"}, {"src/loop/a.py": "import arm\n"})
    packages = workspace_packages([str(tmp_path)])
    assert import_cycles(packages) == ["glove -> learner -> glove"]


def test_a_crowded_top_level_is_named(tmp_path):
    modules = {f"src/pkg/m{i}.py": "" for i in range(9)}
    package(tmp_path, "pkg", {}, {**modules, "src/pkg/room/a.py": ""})
    (pkg,) = workspace_packages([str(tmp_path / "pkg")])
    assert crowded_top_levels(pkg) == [
        "src/pkg: 9 modules at the top level (m0.py, m1.py, m2.py, m3.py, m4.py, m5.py, m6.py, m7.py, "
        "m8.py), at most 8"]
    (tmp_path / "pkg" / "src" / "pkg" / "m8.py").unlink()
    assert crowded_top_levels(pkg) == []


def test_main_is_only_in_cli_and_nodes(tmp_path):
    main = "def main():\n    return 0\n"
    method = "class M:\n    def main(self):\n        pass\n"
    package(tmp_path, "pkg", {}, {"src/pkg/tool.py": main, "src/pkg/emulator/sim.py": main,
                                  "src/pkg/emulator/model.py": method,
                                  "src/pkg/cli/tool.py": main, "src/pkg/nodes/node.py": main})
    (pkg,) = workspace_packages([str(tmp_path)])
    assert mains_outside_rooms(pkg) == ["src/pkg/tool.py", "src/pkg/emulator/sim.py"]


def test_every_cli_module_has_a_stub_that_imports_it(tmp_path):
    package(tmp_path, "pkg", {}, {"src/pkg/cli/__init__.py": "", "src/pkg/cli/train.py": "",
                                  "src/pkg/cli/sweep.py": "", "src/pkg/cli/plot.py": "",
                                  "scripts/train": "#!/usr/bin/env python3\nfrom pkg.cli.train import main\n",
                                  "nodes/sweep": "#!/usr/bin/env python3\nimport pkg.cli.sweep\n",
                                  "scripts/plot.sh": "python -m pkg.cli.plot\n"})
    (pkg,) = workspace_packages([str(tmp_path)])
    assert clis_without_stub(pkg) == [
        "src/pkg/cli/plot.py: no script in scripts/ or nodes/ imports pkg.cli.plot"]


def body(lines: int, indent: str = "    ") -> str:
    return "".join(f"{indent}x = {i}\n" for i in range(lines))


@pytest.mark.parametrize(("test", "expected"), [
    (False, ["502 lines, at most 500", "class Big: 402 lines, at most 400", "long(): 81 lines, at most 80"]),
    (True, ["long(): 81 lines, at most 80"]),
])
def test_sizes_over_the_limits_are_named_and_a_test_is_held_to_the_function_limit(tmp_path, test, expected):
    path = tmp_path / "big.py"
    write(path, "class Big:\n" + body(401) + "def long():\n" + body(80) + "def short():\n" + body(18))
    assert oversized(str(path), test=test) == expected


def test_the_sizes_of_a_package_include_its_tests_and_scripts(tmp_path):
    package(tmp_path, "pkg", {}, {"test/test_a.py": "def test_long():\n" + body(81),
                                  "scripts/tool": "#!/usr/bin/env python3\ndef long():\n" + body(81),
                                  "scripts/data.csv": "def long():\n" + body(81)})
    (pkg,) = workspace_packages([str(tmp_path)])
    assert oversized_in(pkg) == ["scripts/tool: long(): 82 lines, at most 80",
                                 "test/test_a.py: test_long(): 82 lines, at most 80"]
