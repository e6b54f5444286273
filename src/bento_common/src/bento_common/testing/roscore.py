"""A roscore of a test's or a benchmark's own, and the commands run against it."""

from __future__ import annotations

import contextlib
import os
import subprocess
from typing import Iterator, Sequence

from bento_common.launcher import Child, PrivateMaster
from bento_common.testing.launch_files import needs_package

ROS_TIMEOUT = 60.0  # [s] a roscore or a launch coming up on a loaded 2-core machine


class PrivateRoscore(PrivateMaster):
    """A roscore on a free port; ROS_HOME is the work directory, the children's logs are in its log/."""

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
    """A started roscore of the test's own for the ``with`` block; skipped where ROS is not sourced."""
    import pytest

    pytest.importorskip("rosgraph")
    needs_package("bento_common")
    core = PrivateRoscore(work_dir, timeout)
    try:
        core.start(timeout)
        yield core
    finally:
        core.stop()
