"""ACRL policies driving the arm's learned joints live: online learning (Phase II) and deployment (Phase III).

Both run :class:`~acrl_lfd.agent.learner_step.LearnerStep`, the step offline training runs, on the latest live
signals once per update period; online learning and deployment with learning on let the learners learn,
deployment by default takes the policy mean. Around the step sits what a moving arm needs:

* the policy file is checked against the configuration before anything moves (:func:`policy_mismatches`):
  a policy trained for other joints, EMG sensors, state ranges, joint limits, update timing or tile coding
  is refused with every difference listed;
* every command passes :class:`JointSafety` (the velocity bound, and no motion further out at a joint
  limit);
* a stale input (no EMG, joint states or, when learning, targets for ``stale_timeout``) or a disabled
  controller commands zero velocity, and learning resumes with a new episode when it ends.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.agent.features import STATE_SIGNALS, EmgDifferential, Normalizer
from acrl_lfd.agent.learner_step import Command, LearnerStep, Observer, capped_acrl, hold_steps
from acrl_lfd.agent.limit_guard import GuardedCommand, LimitGuard
from acrl_lfd.agent.policy import Policy, PolicyError, code_version
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.presets import load_preset, preset_names
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.runtime.live_inputs import LiveInputs
from acrl_lfd.staleness import checked_stale_timeout
from bento_common.diagnostics import OK, STALE, WARN, Status

_TOLERANCE = 1e-9
_PLANT_TIMING = ("update_period", "action_period", "velocity_bound")


def _close(a: Any, b: Any) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=0.0, atol=_TOLERANCE))


def policy_mismatches(
    metadata: Mapping[str, Any],
    config: Mapping[str, Any],
    limits: Mapping[str, Sequence[float]],
    preset: Mapping[str, Any] | None = None,
) -> list[str]:
    """How a (checked) policy file's metadata differs from what this configuration would feed it.

    ``config`` is the checked lfd.yaml in force, ``limits`` the arm's joint limits, ``preset`` the learning
    preset whose tile coding the file must have (None: not compared). Empty when the policy fits.
    """
    problems = []
    joints = list(config["learned_joints"])
    if list(metadata["joints"]) != joints:
        problems.append(f"joints: the policy drives {metadata['joints']}, the configuration learns {joints}")
        return problems  # nothing per joint can be compared
    emg = EmgDifferential.from_config(config).settings()
    if metadata["emg"] != emg:
        problems.append(f"emg: trained on {metadata['emg']}, the elbow's control uses {emg}")
    ranges = Normalizer.from_config(config, limits).to_dict()
    for name in [*STATE_SIGNALS[:3], *joints]:
        have = metadata["normalization"].get(name)
        if have is None or not _close(have, ranges[name]):
            problems.append(
                f"normalization.{name}: trained with {have}, the configuration gives {ranges[name]}"
            )
    for joint in joints:
        have = metadata["joint_limits"][joint]
        if not _close(have, limits[joint]):
            problems.append(f"joint_limits.{joint}: trained within {have}, the arm's limits are "
                            f"{[float(v) for v in limits[joint]]}")
    trained_plant, plant = metadata["config"]["plant"], config["plant"]
    for key in _PLANT_TIMING:
        if not _close(trained_plant[key], plant[key]):
            problems.append(f"plant.{key}: trained with {trained_plant[key]}, configured {plant[key]}")
    if metadata["tiles"]["num_signals"] != len(STATE_SIGNALS):
        problems.append(f"tiles.num_signals: {metadata['tiles']['num_signals']}, the state has "
                        f"{len(STATE_SIGNALS)} signals")
    if preset is not None:
        wanted = TileCoder.from_config(preset["tiles"]).config()
        if metadata["tiles"] != wanted:
            problems.append(f"tiles: the file's tile coding {metadata['tiles']} is not preset "
                            f"{metadata['preset']!r}'s {wanted}")
    return problems


def named_preset(name: str) -> dict[str, Any] | None:
    """The preset of that name in learning.yaml, or None when the file has none of that name."""
    return load_preset(name) if name in preset_names() else None


def load_checked_policy(
    path: str, config: Mapping[str, Any], limits: Mapping[str, Sequence[float]], seed: int = 0
) -> Policy:
    """A policy file, refused (``PolicyError`` listing every difference) unless it fits ``config``."""
    policy = Policy.load(path, seed=seed)
    problems = policy_mismatches(policy.metadata, config, limits, named_preset(policy.metadata["preset"]))
    if problems:
        raise PolicyError(path, ["does not match the configuration:", *problems] if len(problems) > 1
                          else [f"does not match the configuration: {problems[0]}"])
    return policy


def fresh_policy(
    config: Mapping[str, Any], preset_name: str, limits: Mapping[str, Sequence[float]], seed: int = 0
) -> Policy:
    """Untrained learners of a preset, with the metadata a policy file of them needs (as training writes)."""
    preset = load_preset(preset_name)
    coder = TileCoder.from_config(preset["tiles"])
    joints = list(config["learned_joints"])
    acrl = capped_acrl(preset["acrl"], config["plant"].get("policy_sigma_max"))  # as training builds them
    learners = ACRLGroup.for_coder(acrl, coder, len(joints), seed=seed)
    emg = EmgDifferential.from_config(config)
    metadata = {
        "config": copy.deepcopy(dict(config)),
        "emg": emg.settings(),
        "normalization": Normalizer.from_config(config, limits).to_dict(),
        "joint_limits": {j: [float(v) for v in limits[j]] for j in joints},
        "preset": preset_name,
        "joints": joints,
        "run": 0,
        "seed": int(seed),
        "hash_seed": coder.hash_seed,
        "code_version": code_version(),
        "simulated_minutes": 0.0,
        "training_bags": [],
        "test_bag": None,
        "final_test_error": None,
    }
    return Policy(metadata, coder, learners)


class JointSafety:
    """The last word on every velocity sent to a learned joint: within the bound, never out past a limit.

    A joint within ``margin`` [rad] of a limit (or past it) gets no velocity toward it; motion back into the
    range is allowed. Non-finite commands become zero.
    """

    def __init__(self, lower: Sequence[float], upper: Sequence[float], bound: float, margin: float) -> None:
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        if self.lower.shape != self.upper.shape or not (self.upper > self.lower).all():
            raise ValueError("joint limits must be parallel sequences with upper > lower")
        if not (bound > 0 and margin >= 0):
            raise ValueError("the velocity bound must be > 0 and the limit margin >= 0")
        self.bound = float(bound)
        self.margin = float(margin)

    def __call__(self, commands: Any, angles: Sequence[float]) -> np.ndarray:
        commands = np.asarray(commands, dtype=float)
        out = np.where(np.isfinite(commands), np.clip(commands, -self.bound, self.bound), 0.0)
        angles = np.asarray(angles, dtype=float)
        out[(angles >= self.upper - self.margin) & (out > 0.0)] = 0.0
        out[(angles <= self.lower + self.margin) & (out < 0.0)] = 0.0
        return out


@dataclass
class Tick:
    """What one update period gives: the commands, and why they are zero when they are."""

    commands: np.ndarray  # [rad/s] per learned joint
    active: bool  # the policy acted (False: zero velocity)
    reason: str = ""  # why not: "disabled", "stale: emg", ...
    stepped: dict[str, Any] = field(default_factory=dict)  # per-joint step record when active


#: An input silent for longer than this [s] stops the learned joints, unless a node is told otherwise.
DEFAULT_STALE_TIMEOUT = 0.3


class LivePolicy:
    """The learned joints' learners on live inputs: one :class:`LearnerStep` per update period, made safe.

    Args:
        policy: the learners, tile coder and metadata (from a checked file or :func:`fresh_policy`).
        config: the lfd.yaml in force (plant timing, elbow joint, elbow velocity source).
        limits: the arm's joint limits of the learned joints.
        learn: whether the learners keep learning (they then need ``/lfd/targets`` for their reward).
        stale_timeout: an input silent for longer than this [s] stops the joints.
        limit_margin: :class:`JointSafety`'s margin [rad].
        seed: seed of sampled actions of a frozen policy.
        command: the step's command (:class:`LearnerStep`); default: the limit guard training uses
            (:class:`~acrl_lfd.agent.limit_guard.GuardedCommand`, from the policy's joint limits).
    """

    def __init__(
        self,
        policy: Policy,
        config: Mapping[str, Any],
        limits: Mapping[str, Sequence[float]],
        learn: bool,
        stale_timeout: float,
        limit_margin: float,
        action: str = "mean",
        seed: int = 0,
        command: Command | None = None,
    ) -> None:
        self.stale_timeout = checked_stale_timeout(stale_timeout)
        self.policy = policy
        self.joints = policy.joints
        plant = config["plant"]
        self.period = float(plant["update_period"])
        self.bound = float(plant["velocity_bound"])
        normalizer = Normalizer(policy.metadata["normalization"])
        self.inputs = LiveInputs(
            EmgDifferential.from_settings(policy.metadata["emg"]),
            normalizer,
            config["elbow_joint"],
            self.joints,
            config["alignment"]["elbow_velocity"],
        )
        ranges = [normalizer.lo_hi(j) for j in self.joints]
        observer = Observer(policy.coder, [lo for lo, _ in ranges], [hi - lo for lo, hi in ranges])
        self.learn = bool(learn)
        if command is None:
            # The guard training used: no policy, learning or deployed, can hold a joint at its limit.
            command = GuardedCommand(
                LimitGuard.for_policy(policy, plant), self.bound, policy.learners if self.learn else None
            )
        self.step = LearnerStep(
            policy.learners,
            observer,
            hold_steps(self.period, float(plant["action_period"])),
            self.bound,
            learn=self.learn,
            action="sample" if self.learn else action,
            seed=seed,
            command=command,
        )
        self.safety = JointSafety(
            [limits[j][0] for j in self.joints], [limits[j][1] for j in self.joints], self.bound, limit_margin
        )
        self.needed = ("emg", "joint_states", "targets") if self.learn else ("emg", "joint_states")
        self.enabled = True
        self.updates = 0  # learning updates made (or actions taken, frozen) since start
        self.stopped = 0  # update periods with zero velocity
        self.last_reason = "no update yet"
        self._zero = np.zeros(len(self.joints))
        self._active = False
        self._error_sum = np.zeros(len(self.joints))
        self._error_count = 0

    def set_enabled(self, enabled: bool) -> None:
        self.enabled = bool(enabled)

    def tick(self, now: float) -> Tick:
        """One update period at time ``now`` [s]: the step on the latest inputs, or zero velocity."""
        reason = "" if self.enabled else "disabled"
        if not reason:
            stale = self.inputs.stale(now, self.stale_timeout, self.needed)
            if stale:
                reason = "stale: " + ", ".join(stale)
        if reason:
            if self._active:
                self.step.restart()  # the time away is no transition the learners may learn from
            self._active = False
            self.stopped += 1
            self.last_reason = reason
            return Tick(self._zero.copy(), False, reason)
        self._active = True
        angles = self.inputs.angles
        row = self.inputs.row()
        commands = self.safety(self.step(row, angles, self.inputs.targets), angles)
        self.updates += 1
        self.last_reason = ""
        rewards = self.step.rewards
        if np.isfinite(rewards).all():
            self._error_sum -= rewards
            self._error_count += 1
        return Tick(commands, True, "", self.record(row, commands))

    def record(self, row: np.ndarray, commands: np.ndarray) -> dict[str, Any]:
        """Per joint: the state seen, mu, sigma, the command, reward, value, TD error, target and angle."""
        mu, sigma = self.step.policy()
        learners = self.policy.learners
        value = learners.value if self.learn else np.full(len(self.joints), math.nan)
        return {
            "state": [[*row.tolist(), float(self.step.observer.obs[j, 3])] for j in range(len(self.joints))],
            "mu": np.asarray(mu, dtype=float).tolist(),
            "sigma": np.asarray(sigma, dtype=float).tolist(),
            "action": commands.tolist(),
            "reward": self.step.rewards.tolist(),
            "value": np.asarray(value, dtype=float).tolist(),
            "td_error": np.asarray(self.step.td_error, dtype=float).tolist(),
            "target": self.inputs.targets.tolist(),
            "angle": list(self.inputs.angles),
        }

    def mean_error(self, reset: bool = True) -> np.ndarray:
        """Mean |target - angle| per joint since the last call (NaN where no target was seen)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            error = self._error_sum / self._error_count if self._error_count else self._zero + np.nan
        if reset:
            self._error_sum[:] = 0.0
            self._error_count = 0
        return error

    def policy_to_save(self) -> Policy:
        """The policy with its learning so far, its metadata saying how long it has learned online."""
        metadata = dict(self.policy.metadata)
        metadata["simulated_minutes"] = float(metadata.get("simulated_minutes") or 0.0) + (
            self.updates * self.period / 60.0 if self.learn else 0.0
        )
        online = self.updates if self.learn else 0
        metadata["online_updates"] = int(metadata.get("online_updates") or 0) + online
        return Policy(metadata, self.policy.coder, self.policy.learners)

    def statuses(self, now: float, name: str) -> list[Status]:
        """The diagnostics: OK while acting, WARN when disabled, STALE with the silent inputs named."""
        inputs = self.inputs
        values = {
            "learning": str(self.learn),
            "enabled": str(self.enabled),
            "updates": str(self.updates),
            "stopped periods": str(self.stopped),
        }
        for key in self.needed:
            age = now - inputs.arrived[key]
            values[f"{key} age [s]"] = "never" if math.isinf(age) else f"{age:.3f}"
            values[f"{key} rejected"] = str(inputs.rejected[key])
        for j, joint in enumerate(self.joints):
            values[f"{joint} angle [rad]"] = f"{inputs.angles[j]:.4f}"
        pairs = list(values.items())
        if not self.enabled:
            return [Status(name, WARN, "disabled: zero velocity", "", pairs)]
        if self.last_reason.startswith("stale"):
            return [Status(name, STALE, self.last_reason + " (zero velocity)", "", pairs)]
        if self.last_reason:
            return [Status(name, WARN, self.last_reason, "", pairs)]
        doing = "learning" if self.learn else "driving " + ", ".join(self.joints)
        return [Status(name, OK, doing, "", pairs)]
