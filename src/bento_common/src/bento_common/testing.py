"""Test and benchmark helpers of every package: launch files as roslaunch reads them, a roscore of one's own.

A launch file's test asks what roslaunch would start (``load_launch``) without starting it. A test
that does start nodes runs them on ``private_roscore``: a master on a free port that no lab's arm and
no other test can see, with every child's output kept in a log file to quote when it fails.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from typing import Any, Iterator, Sequence

from bento_common.launcher import Child, PrivateMaster, free_port

__all__ = ["LaunchFile", "PrivateRoscore", "free_port", "load_launch", "needs_package", "private_roscore"]

ROS_TIMEOUT = 60.0  # [s] a roscore or a launch coming up on a loaded 2-core machine


def needs_package(name: str) -> None:
    """Skip the test when ``name`` is not on ROS_PACKAGE_PATH (the workspace environment is not sourced)."""
    import pytest

    rospkg = pytest.importorskip("rospkg")
    try:
        rospkg.RosPack().get_path(name)
    except rospkg.ResourceNotFound:
        pytest.skip("the workspace environment is not sourced (run under tools/env.sh)")


def package_of(path: str) -> str | None:
    """The name in the package.xml of the package that holds ``path``; None outside every package."""
    folder = os.path.dirname(os.path.abspath(path))
    while not os.path.isfile(os.path.join(folder, "package.xml")):
        parent = os.path.dirname(folder)
        if parent == folder:
            return None
        folder = parent
    return ElementTree.parse(os.path.join(folder, "package.xml")).getroot().findtext("name").strip()


@dataclass
class LaunchFile:
    """What roslaunch would start for one launch file and its arguments."""

    config: Any  # roslaunch.config.ROSLaunchConfig

    @property
    def nodes(self) -> dict:
        """Each node by its full name (``/namespace/name``)."""
        return {f"{n.namespace}{n.name}": n for n in self.config.nodes}

    @property
    def names(self) -> list:
        """The nodes' full names, sorted."""
        return sorted(self.nodes)

    @property
    def params(self) -> dict:
        """Each parameter's value by its full name."""
        return {k: p.value for k, p in self.config.params.items()}


def load_launch(path: str, *args: str) -> LaunchFile:
    """``path`` read by roslaunch with ``args`` (``name:=value``), skipped where ROS is not sourced."""
    import pytest

    config_module = pytest.importorskip("roslaunch.config")
    xmlloader = pytest.importorskip("roslaunch.xmlloader")
    package = package_of(path)
    if package:
        needs_package(package)
    config = config_module.ROSLaunchConfig()
    xmlloader.XmlLoader().load(path, config, argv=["roslaunch", *args], verbose=False)
    return LaunchFile(config)


class PrivateRoscore(PrivateMaster):
    """A started roscore on a free port, and commands run against it; ROS_HOME is the work directory."""

    def __init__(self, work_dir: str, timeout: float = ROS_TIMEOUT) -> None:
        super().__init__(os.path.join(str(work_dir), "log"), env={"ROS_HOME": str(work_dir)})
        self.work_dir = str(work_dir)
        self.timeout = timeout

    def run(self, argv: Sequence[str]) -> subprocess.CompletedProcess:
        """A command (``rosparam``, ``rostopic``) run to its end against this master."""
        return subprocess.run(list(argv), capture_output=True, text=True, env=self.env, timeout=self.timeout)

    def has_param(self, name: str) -> bool:
        return self.run(["rosparam", "get", name]).returncode == 0

    def roslaunch(self, name: str, package: str, launch_file: str, *args: str) -> Child:
        """``roslaunch package launch_file args...`` on this master, its output in ``log/<name>.log``."""
        return self.spawn(name, ["roslaunch", "--skip-log-check", package, launch_file, *args])

    def attach(self) -> None:
        """Make this process a client of the master (a benchmark that subscribes itself)."""
        for key in ("ROS_MASTER_URI", "ROS_HOME", "ROS_LOG_DIR", "ROS_HOSTNAME"):
            if key in self.env:
                os.environ[key] = self.env[key]


@contextlib.contextmanager
def private_roscore(work_dir: str, timeout: float = ROS_TIMEOUT) -> Iterator[PrivateRoscore]:
    """A roscore of the test's own, up for the ``with`` block; skipped where ROS is not sourced."""
    import pytest

    pytest.importorskip("rosgraph")
    needs_package("bento_common")
    core = PrivateRoscore(work_dir, timeout)
    try:
        core.start(timeout)
        yield core
    finally:
        core.stop()
