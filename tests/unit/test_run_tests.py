"""tools/run_tests.py's rostest runners: every file runs, the others two at a time, each whole-rig alone."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))

import run_tests

RIG = ("pkg_a/rig_one.test", "pkg_a/rig_two.test", "pkg_a/rig_three.test")
TARGETS = ["_run_tests_pkg_a_rostest_test_rig_one.test", "_run_tests_pkg_a_rostest_test_rig_two.test",
           "_run_tests_pkg_a_rostest_test_rig_three.test", "_run_tests_pkg_a_rostest_test_light.test",
           *(f"_run_tests_pkg_b_rostest_test_light_{i}.test" for i in range(5))]


def _fake_build(tmp_path: Path) -> Path:
    """A build directory whose Makefile lists its targets as CMake's `make help` does; each target logs
    its start and end around a short job."""
    build = tmp_path / "build"
    build.mkdir()
    log = tmp_path / "order.log"
    rules = ["help:", "\t@echo 'The following are some of the valid targets for this Makefile:'",
             "\t@echo '... all (the default if no target is provided)'",
             "\t@echo '... _run_tests_pkg_a'", "\t@echo '... run_tests_pkg_a_rostest_test_light.test'"]
    rules += [f"\t@echo '... {t}'" for t in TARGETS]
    for target in TARGETS:
        # as CMake's: <target> also clears its package's results first, <target>/fast runs only the test
        rules += [f"{target}:", f"\t@echo clear {target} >> {log}",
                  f"{target}/fast:", f"\t@echo start {target} >> {log}", "\t@sleep 0.2",
                  f"\t@echo end {target} >> {log}"]
    (build / "Makefile").write_text("\n".join(rules) + "\n")
    return build


def test_the_targets_are_read_from_make_help_by_package(tmp_path):
    targets = run_tests.rostest_targets(str(_fake_build(tmp_path)))
    assert sorted(targets) == ["pkg_a", "pkg_b"]
    assert sorted(t for names in targets.values() for t in names) == sorted(TARGETS)


def test_a_whole_rig_test_without_a_target_is_named(tmp_path):
    targets = run_tests.rostest_targets(str(_fake_build(tmp_path)))
    rig, others = run_tests.split_whole_rig(targets, RIG)
    assert len(rig) == 3 and len(others) == 6 and not set(rig) & set(others)
    with pytest.raises(ValueError, match=r"pkg_a/renamed\.test"):
        run_tests.split_whole_rig(targets, (*RIG, "pkg_a/renamed.test"))


def test_two_runners_run_every_file_and_each_whole_rig_one_alone(tmp_path):
    build = _fake_build(tmp_path)
    rig, others = run_tests.split_whole_rig(run_tests.rostest_targets(str(build)), RIG)
    results = run_tests.run_rostest_queue(run_tests.RostestQueue(rig, others), str(build), runners=2)
    assert sorted(r[0] for r in results) == sorted(TARGETS) and all(r[1] == 0 for r in results)
    running, beside_a_rig, most_at_once = set(), [], 0
    for line in (tmp_path / "order.log").read_text().splitlines():
        event, target = line.split()
        assert event != "clear", "a rostest's results would be cleared"
        (running.add if event == "start" else running.discard)(target)
        if running & set(rig) and len(running) > 1:
            beside_a_rig.append(sorted(running))
        most_at_once = max(most_at_once, len(running))
    assert beside_a_rig == []
    assert most_at_once == 2  # the other files did run side by side
