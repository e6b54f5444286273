"""ROS message classes for writing bags, from the built workspace or from the package's .msg files.

Writing a bag needs message classes. After ``catkin_make`` they are the generated modules; in a source
checkout that has not been built they are generated in memory from the same ``.msg`` files by genpy,
which gives classes with the same definition text and MD5 sum, so the bags are identical either way.
Reading never needs this: rosbag builds classes from the definitions stored in the bag.
"""

from __future__ import annotations

import importlib
import os
from functools import lru_cache
from typing import Any

from bento_common.validation import ConfigError

_SEPARATOR = "\n" + "=" * 80 + "\n"


def _msg_file(package: str, name: str) -> str:
    candidates = []
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    candidates.append(os.path.join(os.path.dirname(here), package, "msg", name + ".msg"))
    try:
        import rospkg

        candidates.append(os.path.join(rospkg.RosPack().get_path(package), "msg", name + ".msg"))
    except Exception:  # rospkg missing, or the package is not on ROS_PACKAGE_PATH
        pass
    for path in candidates:
        if os.path.isfile(path):
            return path
    raise ConfigError([f"no such file (looked in {', '.join(candidates)})"], f"{package}/msg/{name}.msg",
                      "message definition")


@lru_cache(maxsize=None)
def message_class(type_name: str) -> Any:
    """The Python class of ``package/Name``: generated module if importable, else built from .msg."""
    package, name = type_name.split("/")
    try:
        module = importlib.import_module(package + ".msg")
        return getattr(module, name)
    except (ImportError, AttributeError):
        pass
    import genpy.dynamic
    from std_msgs.msg import Header

    with open(_msg_file(package, name)) as stream:
        text = stream.read()
    # The definition as rosbag stores it: the message, then each dependency. Ours only use Header.
    full_text = text + _SEPARATOR + "MSG: std_msgs/Header\n" + Header._full_text
    classes = genpy.dynamic.generate_dynamic(type_name, full_text)
    return classes[type_name]
