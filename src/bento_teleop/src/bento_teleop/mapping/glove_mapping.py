"""Glove joint angles -> Bento joint positions: the bento_cyberglove mapping (record-phase teleoperation).

Each channel drives one Bento joint from one glove joint or a weighted mean of several (the mean
finger flexion for the hand): ``target = scale * glove + offset``, clamped to ``[min, max]`` and to
the joint's limits in the arm configuration, and moving at most ``max_rate`` [rad/s] from the last
target, so a glove glitch cannot throw the arm. Angles are in rad throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Mapping, Sequence

from bento_common.validation import ConfigError, read_yaml_mapping
from bento_controller.config import ArmConfig
from bento_controller.units import ticks_to_rad
from bento_teleop.mapping.glove_schema import WHAT, validate_glove_mapping, validate_tuning

DEFAULT_TOPIC = "/cyberglove/calibrated/joint_states"


@dataclass(frozen=True)
class GloveChannel:
    joint: str
    weights: tuple[tuple[str, float], ...]  # glove joint, weight (normalised to sum 1)
    scale: float
    offset: float  # [rad]
    min: float  # [rad] after the arm's own limits are applied
    max: float
    max_rate: float  # [rad/s]

    def target(self, glove: Mapping[str, float]) -> float:
        """The unclamped target for one glove sample (a mapping of G_* names to angles)."""
        value = sum(w * glove[name] for name, w in self.weights)
        return self.scale * value + self.offset


def joint_limits(arm: ArmConfig, joint: str) -> tuple[float, float]:
    """The joint's position limits [rad] in the arm's joint frame."""
    config = arm.joint(joint)
    ends = sorted(ticks_to_rad(t, config.direction, config.offset) for t in (config.min, config.max))
    return ends[0], ends[1]


class GloveMapping:
    def __init__(self, channels: Sequence[GloveChannel], rate: float, stale_timeout: float,
                 glove_topic: str = DEFAULT_TOPIC) -> None:
        self.channels = list(channels)
        self.rate = rate
        self.stale_timeout = stale_timeout
        self.glove_topic = glove_topic
        self.last: list[float | None] = [None] * len(self.channels)
        self.glove_joints = sorted({n for c in self.channels for n, _ in c.weights})

    @classmethod
    def from_config(cls, data: Mapping[str, Any], arm: ArmConfig, source: str | None = None) -> GloveMapping:
        validate_glove_mapping(data, source)
        problems, channels = [], []
        for index, entry in enumerate(data["channels"]):
            joint = entry["joint"]
            if joint not in arm.names:
                problems.append(f"channels[{index}] ({joint}).joint: not a joint of the arm "
                                f"(joints: {', '.join(arm.names)})")
                continue
            low, high = joint_limits(arm, joint)
            lo, hi = max(float(entry["min"]), low), min(float(entry["max"]), high)
            if not hi > lo:
                problems.append(f"channels[{index}] ({joint}): [min, max] lies outside the joint's limits "
                                f"[{low:.3f}, {high:.3f}] rad")
                continue
            glove = entry["glove"]
            weights = {glove: 1.0} if isinstance(glove, str) else {k: float(v) for k, v in glove.items()}
            total = sum(weights.values())
            channels.append(GloveChannel(joint, tuple((k, w / total) for k, w in weights.items() if w > 0),
                                         float(entry["scale"]), float(entry["offset"]), lo, hi,
                                         float(entry["max_rate"])))
        if problems:
            raise ConfigError(problems, source, WHAT)
        return cls(channels, float(data.get("rate", 25.0)), float(data.get("stale_timeout", 0.25)),
                   str(data.get("glove_topic", DEFAULT_TOPIC)))

    @property
    def joint_names(self) -> list[str]:
        return [c.joint for c in self.channels]

    def reset(self) -> None:
        """Forget the last targets: the next sample's targets are taken as they are (within limits)."""
        self.last = [None] * len(self.channels)

    def targets(self, names: Sequence[str], positions: Sequence[float], dt: float) -> list[float]:
        """Bento joint targets [rad] for one glove sample, ``dt`` [s] after the previous one.

        A sample that lacks a glove joint the mapping needs, or holds a non-finite angle there, raises
        ValueError and changes nothing.
        """
        if len(names) != len(positions):
            raise ValueError(f"the glove sample has {len(names)} names and {len(positions)} positions")
        glove = dict(zip(names, positions))
        missing = [n for n in self.glove_joints if n not in glove]
        if missing:
            raise ValueError(f"the glove sample lacks {', '.join(missing)}")
        bad = [n for n in self.glove_joints if not math.isfinite(glove[n])]
        if bad:
            raise ValueError(f"the glove sample holds non-finite angles for {', '.join(bad)}")
        out = []
        for i, channel in enumerate(self.channels):
            target = min(max(channel.target(glove), channel.min), channel.max)
            previous = self.last[i]
            if previous is not None:
                step = channel.max_rate * max(dt, 0.0)
                target = min(max(target, previous - step), previous + step)
            out.append(target)
        self.last = list(out)
        return out

    def set_channel(self, index: int, scale: float, offset: float, max_rate: float) -> None:
        """Retune one channel (dynamic_reconfigure); invalid values raise ConfigError and change nothing."""
        validate_tuning({"scale": scale, "offset": offset, "max_rate": max_rate}, self.channels[index].joint)
        self.channels[index] = replace(self.channels[index], scale=scale, offset=offset, max_rate=max_rate)


def load_glove_mapping(path: str, arm: ArmConfig) -> GloveMapping:
    """Read and validate a preset; every problem is listed, each naming the file and the key."""
    return GloveMapping.from_config(read_yaml_mapping(path, WHAT), arm, source=path)
