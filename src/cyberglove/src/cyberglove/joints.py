"""Glove joint names shared by every node that publishes or consumes glove joint states.

The names follow the Shadow Robot ``G_*`` convention that ROS CyberGlove drivers use, so bags and
calibrations carry over. An 18-sensor glove reports the 22-sensor set without the four distal
interphalangeal (DIJ) joints, in the same order.
"""

from __future__ import annotations

GLOVE_22_JOINT_NAMES = (
    "G_ThumbRotate", "G_ThumbMPJ", "G_ThumbIJ", "G_ThumbAb",
    "G_IndexMPJ", "G_IndexPIJ", "G_IndexDIJ",
    "G_MiddleMPJ", "G_MiddlePIJ", "G_MiddleDIJ", "G_MiddleIndexAb",
    "G_RingMPJ", "G_RingPIJ", "G_RingDIJ", "G_RingMiddleAb",
    "G_PinkieMPJ", "G_PinkiePIJ", "G_PinkieDIJ", "G_PinkieRingAb",
    "G_PalmArch", "G_WristPitch", "G_WristYaw",
)

GLOVE_18_JOINT_NAMES = tuple(name for name in GLOVE_22_JOINT_NAMES if not name.endswith("DIJ"))


def joint_names(sensor_count: int) -> tuple:
    """The joint names for a glove that reports ``sensor_count`` sensors (18 or 22)."""
    if sensor_count == 18:
        return GLOVE_18_JOINT_NAMES
    if sensor_count == 22:
        return GLOVE_22_JOINT_NAMES
    raise ValueError(f"a CyberGlove reports 18 or 22 sensors, not {sensor_count}")
