"""One update of the learned joints' learners: the step that offline training, the online learner and
deployment all run.

Every loop that moves the learned joints with ACRL policies does the same thing at each update: the reward
of the state reached, the features of that state, the learners' update (or, frozen, nothing), a new action
when the held one has persisted for the action period, and the velocity command sent to the joints. Only
where the signals come from (a precomputed demonstration or live topics) and where the command goes (the
simulated plant or the arm) differ. Keeping the step in one place means a change to it, such as a guard on
the command near the joint limits, holds for training, the online learner and the deployed policy alike,
and that the online learner makes exactly the updates training makes on the same inputs.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from acrl_lfd.agent.features import reward
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.group import DEFAULT_SIGMA_MAX, BlockNoise
from acrl_lfd.learning.tiles import HistoryCoder, TileCoder

ACTIONS = ("sample", "mean")


def hold_steps(update_period: float, action_period: float) -> int:
    """Updates an action persists: the fewest whole update periods that last ``action_period``."""
    return max(1, math.ceil(action_period / update_period - 1e-9))


def capped_acrl(acrl: Mapping[str, Any], policy_sigma_max: float | None) -> dict[str, Any]:
    """A preset's ``acrl`` settings with the plant's ceiling on sigma (``plant.policy_sigma_max``)."""
    acrl = dict(acrl)
    if policy_sigma_max is not None:
        acrl["sigma_max"] = min(float(acrl.get("sigma_max", DEFAULT_SIGMA_MAX)), float(policy_sigma_max))
    return acrl


class Observer:
    """Each joint's tile-coder input, built in place: the shared signals row plus the joint's own angle.

    ``features`` codes all joints' inputs at once (one batch through the tile coder); with ``history > 1``
    a :class:`~acrl_lfd.learning.tiles.HistoryCoder` keeps each joint's older observations' tiles. The
    joints may be several runs' (the seeds of a batch times the learned joints: their ranges tiled), all
    sharing the signals row.
    """

    def __init__(self, coder: TileCoder, angle_lo: Sequence[float], angle_span: Sequence[float]) -> None:
        joints = len(angle_lo)
        self.obs = np.empty((joints, 4))
        self.lo = np.array(angle_lo, dtype=np.float64)
        self.inv_span = 1.0 / np.array(angle_span, dtype=np.float64)
        self._angle = np.empty(joints)
        if coder.history == 1:
            self._code = coder.active_batch
        else:
            self._code = HistoryCoder(coder, batch=joints).push

    def features(self, row: np.ndarray, angles: Sequence[float]) -> np.ndarray:
        """Active features (joints, m) of the state <s_1, theta_e, dtheta_e, theta_j> of every joint."""
        obs, u = self.obs, self._angle
        obs[:, :3] = row
        np.subtract(angles, self.lo, out=u)
        u *= self.inv_span
        np.maximum(u, 0.0, out=u)
        np.minimum(u, 1.0, out=u)
        obs[:, 3] = u
        return self._code(obs)


def bounded_command(actions: Any, bound: float, out: np.ndarray | None = None) -> np.ndarray:
    """The velocities [rad/s] sent to the joints: the held actions within +-``bound``, non-finite ones 0.

    The learner keeps its unbounded sample (its compatible features need it); what reaches a joint is this.
    """
    actions = np.asarray(actions, dtype=np.float64)
    out = np.clip(actions, -bound, bound, out=out)
    out[~np.isfinite(actions)] = 0.0
    return out


#: ``command(angles, actions) -> velocities``: how the held actions become what the joints are sent.
Command = Callable[[Sequence[float], np.ndarray], np.ndarray]


class LearnerStep:
    """The per-update step of the learned joints' learners (one ACRL learner per joint, as a group).

    Call it once per update period with the normalized signals row ``(s_1, theta_e, dtheta_e)``, the joints'
    angles and their targets; it returns the velocity commands to hold until the next call. Every command
    to a learned joint is made by the step's ``command`` (by default the actions within the velocity
    bound): a guard on the commands, such as one that keeps a policy from holding a joint at its limit, is
    given here, and then holds for training, the online learner and deployment alike.

    Args:
        learners: the joints' learners.
        observer: builds their features from the signals row and the angles.
        hold_steps: updates an action persists (the action period in whole updates).
        bound: the velocity bound [rad/s] of every command.
        learn: whether the learners learn (training, online learning, deployment with learning on); frozen
            learners only act.
        action: ``"sample"`` (the Gaussian policy's sample) or ``"mean"`` (the deployed behaviour). Learners
            that learn always sample, as their updates assume.
        seed: seed of a frozen policy's sampled actions (learning learners use their own noise), or one
            seed per equal block of the learners (the seeds of a batch), each block drawing as alone.
        command: ``command(angles, actions) -> velocities`` (default: :func:`bounded_command` at ``bound``).
    """

    def __init__(
        self,
        learners: ACRLGroup,
        observer: Observer,
        hold_steps: int,
        bound: float,
        learn: bool = True,
        action: str = "sample",
        seed: int | Sequence[int] = 0,
        command: Command | None = None,
    ) -> None:
        if action not in ACTIONS:
            raise ValueError(f"action must be one of {ACTIONS}, got {action!r}")
        if learn and action != "sample":
            raise ValueError("learning learners take sampled actions")
        if int(hold_steps) < 1 or not bound > 0:
            raise ValueError("hold_steps must be >= 1 and bound > 0")
        self.learners = learners
        self.observer = observer
        self.hold_steps = int(hold_steps)
        self.bound = float(bound)
        self.learn = bool(learn)
        self.action = action
        self._command = command if command is not None else self._bounded
        joints = learners.learners
        self._noise = BlockNoise(seed, joints)
        self.rewards = np.empty(joints)  # of the state reached: -|target - angle| [rad]
        self.actions = np.zeros(joints)  # the held actions (a learner's own, unbounded)
        self.commands = np.zeros(joints)  # what the joints are sent [rad/s]
        self.mu = np.zeros(joints)  # the policy at the state reached
        self.sigma = np.ones(joints)
        self.td_error = np.zeros(joints)  # the update's TD errors (0 while frozen)
        self.updates = 0  # calls so far

    def __call__(self, row: np.ndarray, angles: Sequence[float], targets: Any) -> np.ndarray:
        """One update; returns the commands [rad/s] (the step's own array) to hold for one update period."""
        reward(targets, angles, out=self.rewards)
        x = self.observer.features(row, angles)
        learners = self.learners
        new_action = self.updates % self.hold_steps == 0
        if self.learn:
            if self.updates:
                self.td_error = learners.update(self.rewards, x)
            else:
                learners.start(x)
            if new_action:
                self.actions = learners.act()
        elif new_action:
            mu, sigma = learners.policy(x)
            self.mu, self.sigma = mu, sigma
            self.actions = mu if self.action == "mean" else mu + sigma * self._noise.draw()
        self.updates += 1
        self.commands = self._command(angles, self.actions)
        return self.commands

    def _bounded(self, _angles: Sequence[float], actions: np.ndarray) -> np.ndarray:
        return bounded_command(actions, self.bound, out=self.commands)

    def policy(self) -> tuple[np.ndarray, np.ndarray]:
        """(mu, sigma) of the policy at the state of the last call."""
        if self.learn:
            return self.learners.mu, self.learners.sigma
        return self.mu, self.sigma

    def restart(self) -> None:
        """The next call begins a new episode: traces cleared, a new action taken (e.g. after a pause).

        A command with a history of its own (the limit guard's count of pushing steps and its move back)
        forgets it too: while paused, the joints may have been moved by something else.
        """
        self.updates = 0
        reset = getattr(self._command, "reset", None)
        if callable(reset):
            reset()
