"""The virtual subject in real time: what it does at each moment, from the elbow it sees.

The offline synthesizer (:mod:`acrl_lfd.subject.virtual_subject`) computes a whole session at once; here
the same subject (its schedule of curls, its muscle control, its glove hand) is stepped at the live
node's rate against the real, emulated arm. Each step gives the muscle activity per control channel, the
training wrist's roll and the glove hand's 18 angles; :mod:`acrl_lfd.subject.live_emg` turns the muscle
activity into an emulator's activation levels. Noise is drawn from the subject's seeded generator, so two
runs against the same arm do the same thing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from acrl_lfd.subject.muscles import MuscleControl
from acrl_lfd.subject.virtual_subject import VirtualSubject, glove_from_posture
from bento_teleop.mapping.emg_config import load_mapping


@dataclass
class LiveStep:
    """What the subject does at one moment (``time`` s after it started)."""

    time: float
    intent: float  # the elbow angle it aims for [rad]
    drive: float  # the fraction of full elbow speed it asks for, [-1, 1]
    emg_std: np.ndarray  # per channel of the control mapping, the muscle's EMG std [sensor units]
    roll: float  # the training wrist's roll [rad]
    glove: np.ndarray  # (18,) glove angles [rad], cyberglove.joints.GLOVE_18_JOINT_NAMES
    targets: np.ndarray  # (3,) the noise-free demonstrated angles of the learned joints [rad]


class LiveSubject:
    """Steps a :class:`VirtualSubject` in real time against the arm.

    ``control_path`` is the proportional-control mapping that moves the elbow (bento_trigno.yaml for the
    Trigno, bento_myo.yaml for the Myo): the subject's effort is reckoned in its channels. The schedule
    spans the configuration's ``live.horizon`` seconds; after that the subject rests.
    """

    def __init__(self, subject: VirtualSubject, control_path: str, seed: int | None = None) -> None:
        cfg = subject.config
        self.subject = subject
        self.horizon = float(cfg["live"]["horizon"])
        self.rate = float(cfg["live"]["rate"])
        self.seed = int(cfg["session"]["seed"] if seed is None else seed)
        self.rng = np.random.default_rng(self.seed)
        self.schedule = subject._schedule(self.horizon, self.rng)
        self.control = load_mapping(control_path)
        self.muscles = MuscleControl(self.control, subject.elbow_joint, cfg["subject_control"], control_path)
        self.mapping = subject.mapping
        self.glove_model: Any = cfg["glove"]
        self.roll_noise = float(cfg["noise"]["roll"])
        self.glove_noise = float(cfg["noise"]["glove"])

    @property
    def channels(self) -> list:
        """The control mapping's channels (name, sensor, gain, threshold, max), in emg_std's order."""
        return list(self.control.channels)

    def step(self, t: float, elbow: float | None) -> LiveStep:
        """The subject at ``t`` s, seeing the elbow at ``elbow`` rad (None: not seen yet, so it rests)."""
        at = np.array([float(t)])
        intent, intent_velocity = (float(v[0]) for v in self.schedule.elbow(at))
        drive = 0.0 if elbow is None else self.muscles.drive(intent, intent_velocity, float(elbow))
        targets = np.array([float(self.schedule.posture(joint, at)[0]) for joint in self.mapping.JOINTS])
        rotation, pitch, hand = targets
        roll = float(self.mapping.roll_for(rotation)) + self.roll_noise * float(self.rng.standard_normal())
        glove = glove_from_posture(
            self.mapping, self.glove_model, np.array([pitch]), np.array([hand]), self.glove_noise, self.rng
        )[0]
        return LiveStep(
            time=float(t), intent=intent, drive=drive, emg_std=self.muscles.std(drive), roll=roll,
            glove=glove, targets=targets,
        )  # fmt: skip
