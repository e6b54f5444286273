"""The Bento arm as the pipeline sees it: joint limits [rad] from bento_controller's arm configuration."""

from __future__ import annotations

import os
from typing import Sequence

from acrl_lfd.config import package_config_path
from bento_common.validation import ConfigError
from bento_controller.config import load_arm_config
from bento_controller.units import ticks_to_rad


def arm_joint_limits(arm_config: str, joints: Sequence[str]) -> dict[str, tuple[float, float]]:
    """Each joint's [lo, hi] angle limits [rad] from a bento_controller arm configuration file.

    ``arm_config`` is a file name in bento_controller's config directory, or a path.
    """
    path = arm_config if os.path.isfile(arm_config) else package_config_path("bento_controller", arm_config)
    arm = load_arm_config(path)
    limits = {}
    for name in joints:
        if name not in arm.names:
            raise ConfigError([f"has no joint {name!r} (it has {arm.names})"], path, "arm configuration")
        joint = arm.joint(name)
        ends = sorted(float(ticks_to_rad(t, joint.direction, joint.offset)) for t in (joint.min, joint.max))
        limits[name] = (ends[0], ends[1])
    return limits

