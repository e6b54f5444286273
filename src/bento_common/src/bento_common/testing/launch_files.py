"""Launch files as roslaunch reads them, so a test can ask which nodes and parameters an argument brings."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from typing import Any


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
    """``path`` read by roslaunch with ``args`` (``name:=value``); the test is skipped where the workspace
    holding the file is not sourced (``$(find ...)`` could not resolve)."""
    import pytest

    config_module = pytest.importorskip("roslaunch.config")
    xmlloader = pytest.importorskip("roslaunch.xmlloader")
    package = package_of(path)
    if package:
        needs_package(package)
    config = config_module.ROSLaunchConfig()
    xmlloader.XmlLoader().load(path, config, argv=["roslaunch", *args], verbose=False)
    return LaunchFile(config)
