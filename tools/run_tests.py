#!/usr/bin/env python3
"""Run every test of the workspace and print one summary line, `N passed, N failed`.

Steps: lint (ruff, vermin for Python 3.8, catkin_lint), the pytest suites of every package's core
and of tests/unit, beside them the ROS-free core suites again under Python 3.8 with Noetic's numpy
and scipy (when a Python 3.8 is available), then the rostests: built by `catkin_make tests`, run by
catkin's per-file targets on two runners, each whole-rig one alone (WHOLE_RIG_ROSTESTS). All
results land as JUnit XML in build/test_results, which is also what `catkin_test_results` reads, so
the summary counts exactly what the XML records.
"""

from __future__ import annotations

import argparse
import glob
import os
import shutil
import subprocess
import sys
import threading
import time
import xml.etree.ElementTree as ET
from xml.sax.saxutils import escape, quoteattr

WORKSPACE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(WORKSPACE, "build", "test_results")


def start(step: str, command: list, log_name: str) -> tuple:
    """Start one command with its output going to build/test_logs; finish() waits for it."""
    print(f"[test] {step}: {' '.join(command)}", flush=True)
    log_dir = os.path.join(WORKSPACE, "build", "test_logs")
    os.makedirs(log_dir, exist_ok=True)
    log_path = os.path.join(log_dir, log_name)
    log = open(log_path, "w")  # noqa: SIM115 (closed by finish(), once the process has ended)
    proc = subprocess.Popen(command, cwd=WORKSPACE, stdout=log, stderr=subprocess.STDOUT, text=True)
    return step, proc, log, log_path, time.monotonic()


def finish(started: tuple) -> tuple:
    """Wait for a started command and return (exit code, seconds, output)."""
    step, proc, log, log_path, began = started
    code = proc.wait()
    log.close()
    elapsed = time.monotonic() - began
    print(f"[test] {step}: exit {code} in {elapsed:.1f} s", flush=True)
    return code, elapsed, read_text(log_path)


def run(step: str, command: list, log_name: str) -> tuple:
    """Run one command, keep its output in build/test_logs, and return (exit code, seconds, output)."""
    return finish(start(step, command, log_name))


def write_junit(path: str, suite: str, cases: list, skipped: bool = False) -> None:
    """Record non-JUnit steps (lint) as test cases: cases are (name, ok, output, seconds)."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    failures = sum(1 for _, ok, _, _ in cases if not ok)
    lines = [f'<testsuite name={quoteattr(suite)} tests="{len(cases)}" failures="{failures}" errors="0">']
    for name, ok, output, seconds in cases:
        lines.append(f'  <testcase classname={quoteattr(suite)} name={quoteattr(name)} time="{seconds:.3f}">')
        if skipped:
            lines.append('    <skipped message="not available on this machine"/>')
        elif not ok:
            lines.append(f'    <failure message="{name} failed">{escape(output[-20000:])}</failure>')
        lines.append("  </testcase>")
    lines.append("</testsuite>")
    with open(path, "w") as out:
        out.write("\n".join(lines) + "\n")


def lint() -> None:
    cases = []
    for name, command in (
        ("ruff", ["ruff", "check", "."]),
        # ROS Noetic runs Python 3.8: nothing may need a newer interpreter.
        ("vermin", ["vermin", "--target=3.8-", "--violations", "--no-tips", "--exclude-regex",
                    r"(^|/)(build|devel|install|\.venv)/", "src", "tests", "tools"]),
        ("catkin_lint", ["catkin_lint", "-W2", "--strict", "--quiet", "--ignore", "uninstalled_script",
                         "--ignore", "package_path_name", "src", "tests"]),
    ):
        code, seconds, output = run(f"lint {name}", command, f"lint_{name}.log")
        if code != 0:
            print(output[-4000:])
        cases.append((name, code == 0, output, seconds))
    write_junit(os.path.join(RESULTS, "lint", "lint.xml"), "lint", cases)


#: The pytest suites in two halves of about equal time, run side by side: acrl_lfd's learning tests
#: alone take about as long as every other package's together.
PYTEST_SHARES = (("acrl_lfd", ["src/acrl_lfd/test/unit"]), ("others", None))


def start_pytest_suites() -> list:
    every = [*sorted(glob.glob(os.path.join("src", "*", "test", "unit"))), "tests/unit"]
    taken = {d for _, dirs in PYTEST_SHARES if dirs for d in dirs}
    started = []
    for name, dirs in PYTEST_SHARES:
        test_dirs = dirs if dirs is not None else [d for d in every if d not in taken]
        junit = os.path.join(RESULTS, "pytest", f"pytest_{name}.xml")
        started.append((junit, start(
            f"pytest ({name})",
            [sys.executable, "-m", "pytest", "-q", "--import-mode=importlib", "-p", "no:cacheprovider",
             f"--junitxml={junit}", "-o", "junit_family=xunit1", *test_dirs], f"pytest_{name}.log")))
    return started


def finish_pytest_suites(started: list) -> None:
    for junit, process in started:
        code, seconds, output = finish(process)
        print("\n".join(output.rstrip().splitlines()[-15:]))
        if code not in (0, 1) or not os.path.exists(junit):
            # Collection errors, an internal error or no tests at all: record it as a failed case.
            name = os.path.basename(junit)[: -len(".xml")]
            write_junit(os.path.join(RESULTS, "pytest", f"{name}_run.xml"), "pytest",
                        [("pytest run", False, output, seconds)])


def read_text(path: str) -> str:
    """The file's contents, or "" when it does not exist."""
    if not os.path.exists(path):
        return ""
    with open(path) as text:
        return text.read()


def find_python38() -> str:
    """A Python 3.8 interpreter: $PYTHON38, python3.8 on PATH, or one installed by pyenv."""
    candidates = [os.environ.get("PYTHON38", ""), shutil.which("python3.8") or ""]
    pyenv_root = os.environ.get("PYENV_ROOT", os.path.expanduser("~/.pyenv"))
    candidates += sorted(glob.glob(os.path.join(pyenv_root, "versions", "3.8*", "bin", "python3.8")))
    for candidate in candidates:
        # A pyenv shim is on PATH even where that version is not selected: ask the interpreter itself.
        if candidate and subprocess.run(
            [candidate, "-c", "import sys; sys.exit(sys.version_info[:2] != (3, 8))"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        ).returncode == 0:
            return candidate
    return ""


def start_noetic_core_suites():
    """The ROS-free core tests under Python 3.8 with Noetic's numpy 1.17 and scipy 1.3.

    Returns what finish_noetic_core_suites() waits for, or None when there is nothing to wait for.
    """
    junit = os.path.join(RESULTS, "pytest_noetic", "pytest.xml")
    python38 = find_python38()
    if not python38:
        print("[test] noetic core: no Python 3.8 interpreter found; skipped")
        write_junit(junit, "noetic_core", [("python 3.8 core tests", True, "", 0.0)], skipped=True)
        return None
    venv = os.path.join(WORKSPACE, "build", "venv_noetic")
    requirements = os.path.join(WORKSPACE, "tools", "requirements-noetic.txt")
    nodeps = os.path.join(WORKSPACE, "tools", "requirements-nodeps.txt")
    stamp = os.path.join(venv, "requirements.txt")
    if read_text(stamp) != read_text(requirements) + read_text(nodeps):
        shutil.rmtree(venv, ignore_errors=True)
        for step, command in (("noetic venv", [python38, "-m", "venv", venv]),
                              ("noetic pip", [os.path.join(venv, "bin", "python"), "-m", "pip", "install",
                                              "-q", "--disable-pip-version-check", "-r", requirements]),
                              ("noetic pip (no deps)", [os.path.join(venv, "bin", "python"), "-m", "pip",
                                                        "install", "-q", "--disable-pip-version-check",
                                                        "--no-deps", "-r", nodeps])):
            code, seconds, output = run(step, command, "noetic_venv.log")
            if code != 0:
                print(output[-3000:])
                write_junit(junit, "noetic_core", [(step, False, output, seconds)])
                return None
        with open(stamp, "w") as out:
            out.write(read_text(requirements) + read_text(nodeps))
    cores = sorted(glob.glob(os.path.join("src", "*", "src")))
    env_path = os.pathsep.join(os.path.join(WORKSPACE, core) for core in cores)
    command = ["env", f"PYTHONPATH={env_path}", os.path.join(venv, "bin", "python"), "-m", "pytest", "-q",
               "--import-mode=importlib", "-p", "no:cacheprovider", "-m", "not ros", f"--junitxml={junit}",
               "-o", "junit_family=xunit1", "-o", "junit_suite_name=noetic_core",
               *sorted(glob.glob(os.path.join("src", "*", "test", "unit")))]
    return junit, start("noetic core (Python 3.8, numpy 1.17, scipy 1.3)", command, "pytest_noetic.log")


def finish_noetic_core_suites(started) -> None:
    if started is None:
        return
    junit, process = started
    code, seconds, output = finish(process)
    print("\n".join(output.rstrip().splitlines()[-5:]))
    if code not in (0, 1) or not os.path.exists(junit):
        write_junit(os.path.join(RESULTS, "pytest_noetic", "pytest_run.xml"), "noetic_core",
                    [("pytest run", False, output, seconds)])


#: Rostests that run the whole simulated rig in real time (emulators, drivers, mapping, learners, rosbag).
#: Alone, one of them keeps a slow 2-core machine's CPU 90-97 % busy; anything beside it (another one, or
#: a driver's rostest) made the emulated devices miss their rates and the learners their 25 Hz. The
#: rostest runners run each of them alone.
WHOLE_RIG_ROSTESTS = ("acrl_lfd/deploy_launch.test", "acrl_lfd/gvf_launch.test",
                      "acrl_lfd/learn_online.test", "acrl_lfd/record_demonstration.test")


def rostest_targets(build: str) -> dict:
    """catkin's per-file targets that only run a rostest (``_run_tests_<pkg>_rostest_<file>``), by package."""
    listing = subprocess.run(["make", "-C", build, "help"], capture_output=True, text=True, check=True).stdout
    targets: dict = {}
    for line in listing.splitlines():
        name = line.strip().lstrip(". ")
        if name.startswith("_run_tests_") and name.endswith(".test") and "_rostest_" in name:
            package = name[len("_run_tests_"): name.index("_rostest_")]
            targets.setdefault(package, []).append(name)
    return targets


def split_whole_rig(targets: dict, whole_rig: tuple = WHOLE_RIG_ROSTESTS) -> tuple:
    """(whole-rig targets, the others); ValueError naming a whole-rig test that has no target."""
    rig, missing = [], []
    for entry in whole_rig:
        package, test = entry.split("/", 1)
        name = f"_run_tests_{package}_rostest_test_{test.replace('/', '_')}"
        (rig.append(name) if name in targets.get(package, []) else missing.append(entry))
    if missing:
        raise ValueError(f"WHOLE_RIG_ROSTESTS names rostests that have no target: {', '.join(missing)}")
    others = [t for names in targets.values() for t in names if t not in rig]
    return rig, others


class RostestQueue:
    """For a few runners: first the whole-rig ones, each alone, then the others side by side."""

    def __init__(self, rig: list, others: list) -> None:
        self._rig, self._others = list(rig), list(others)
        self._whole_rig = set(rig)
        self._running: list = []
        self._changed = threading.Condition()

    def take(self) -> str | None:
        """The next target to run now (None: nothing is left), once the rule allows it to start."""
        with self._changed:
            while True:
                if self._rig:  # the whole-rig ones come first, each once nothing else runs
                    if not self._running:
                        return self._start(self._rig)
                elif not self._whole_rig.intersection(self._running):
                    return self._start(self._others) if self._others else None
                self._changed.wait()

    def _start(self, pending: list) -> str:
        self._running.append(pending.pop(0))
        return self._running[-1]

    def done(self, target: str) -> None:
        with self._changed:
            self._running.remove(target)
            self._changed.notify_all()


def run_rostest_queue(queue: RostestQueue, build: str, runners: int) -> list:
    """Run the queue's targets on ``runners`` threads: (target, exit code, seconds, log path) for each."""
    log_dir = os.path.join(build, "test_logs", "rostest")
    os.makedirs(log_dir, exist_ok=True)
    results, lock = [], threading.Lock()

    def runner() -> None:
        while True:
            target = queue.take()
            if target is None:
                return
            log_path = os.path.join(log_dir, f"{target[len('_run_tests_'):]}.log")
            began = time.monotonic()
            try:
                with open(log_path, "w") as log:
                    # CMake's <target>/fast skips the target's dependencies: catkin makes every rostest
                    # depend on clearing its package's results, which would delete what a file of the
                    # same package wrote before (or is writing beside it). main() cleared them all.
                    try:
                        code = subprocess.call(["make", "-C", build, f"{target}/fast"], cwd=WORKSPACE,
                                               stdout=log, stderr=subprocess.STDOUT)
                    except OSError as error:  # no make: recorded as this file's failure, not lost
                        log.write(f"could not run make: {error}\n")
                        code = 127
            finally:
                queue.done(target)
            with lock:
                results.append((target, code, time.monotonic() - began, log_path))

    threads = [threading.Thread(target=runner, name=f"rostest-runner-{i}") for i in range(runners)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return results


def rostests(runners: int) -> None:
    """Build the tests, then run every rostest file on ``runners`` runners, each whole-rig one alone."""
    build = os.path.join(WORKSPACE, "build")
    failed = []
    code, seconds, output = run("rostest build", ["catkin_make", "--source", ".", "tests"],
                                "rostest_build.log")
    if code != 0:
        failed.append(("catkin_make tests", output, seconds))
    else:
        try:
            rig, others = split_whole_rig(rostest_targets(build))
        except ValueError as error:
            rig, others = [], []
            failed.append(("rostest targets", str(error), 0.0))
        print(f"[test] rostest: {len(rig) + len(others)} files on {runners} runners, "
              f"the {len(rig)} whole-rig ones alone", flush=True)
        began = time.monotonic()
        results = run_rostest_queue(RostestQueue(rig, others), build, runners)
        print(f"[test] rostest: done in {time.monotonic() - began:.1f} s", flush=True)
        failed.extend((target, read_text(log), seconds) for target, code, seconds, log in results if code)
    for step, output, _ in failed:
        print(f"[test] {step} failed:\n{output[-6000:]}")
    if failed:
        write_junit(os.path.join(RESULTS, "rostest", "run_tests.xml"), "rostest",
                    [(step, False, output, seconds) for step, output, seconds in failed])


def summarize() -> int:
    passed = failed = skipped = 0
    failures = []
    for path in sorted(glob.glob(os.path.join(RESULTS, "**", "*.xml"), recursive=True)):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as error:
            failed += 1
            failures.append(f"{os.path.relpath(path, WORKSPACE)}: unreadable result file ({error})")
            continue
        for case in root.iter("testcase"):
            name = f"{case.get('classname', '')}.{case.get('name', '')}"
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                failures.append(f"{name} ({os.path.relpath(path, WORKSPACE)})")
            elif case.find("skipped") is not None:
                skipped += 1
            else:
                passed += 1
    for failure in failures:
        print(f"[test] FAILED {failure}")
    suffix = f", {skipped} skipped" if skipped else ""
    print(f"{passed} passed, {failed} failed{suffix}")
    return 0 if failed == 0 and passed > 0 else 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-rostest", action="store_true", help="only lint and pytest")
    parser.add_argument("--lint-only", action="store_true", help="only ruff and catkin_lint")
    parser.add_argument("--rostest-runners", type=int, default=2, help="rostest files run side by side")
    args = parser.parse_args()
    shutil.rmtree(RESULTS, ignore_errors=True)
    os.makedirs(RESULTS)
    lint()
    if args.lint_only:
        return summarize()
    # The pytest runs are independent: run them side by side on the machine's cores.
    noetic = start_noetic_core_suites()
    pytest_run = start_pytest_suites()
    finish_pytest_suites(pytest_run)
    finish_noetic_core_suites(noetic)
    if not args.skip_rostest:
        rostests(args.rostest_runners)
    return summarize()


if __name__ == "__main__":
    sys.exit(main())
