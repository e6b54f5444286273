"""Chapter 5's task: the virtual subject reaches for one of three objects per trial.

The elbow movement and so the EMG are drawn as for every trial of the virtual subject; what differs
between the objects is the grasp: each object has its own flexed posture of the wrist and hand (the
subject's trial-to-trial variation is kept around it). Trials come in blocks of three that show every
object once, in a random order. The camera sees the trial's object from ``visible_before`` seconds before
the reach until the return ends, and nothing during the rest of the rest; how near the hand is (the
approach, 0 at rest to 1 at the top of the reach) follows the elbow.

The subject's EMG is also given as a Myo armband would read it: raw counts of 8 pods at 200 Hz, two of
which sit over the muscles (pods 3 and 8 in the thesis), the others seeing some crosstalk.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from acrl_lfd.subject.virtual_subject import LEARNED_JOINTS, Schedule, Session, VirtualSubject
from bento_common.validation import (
    FRACTION,
    NAME,
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    POSITIVE,
    POSITIVE_INT,
    ConfigError,
    check,
    section,
)

NONE = "none"

_POSTURE = {
    "type": "object",
    "required": list(LEARNED_JOINTS),
    "additionalProperties": False,
    "properties": {j: {"type": "number"} for j in LEARNED_JOINTS},
}
SCHEMA: dict = {
    "type": "object",
    "required": ["sessions", "subject", "objects", "myo", "camera", "topics"],
    "additionalProperties": False,
    "properties": {
        "sessions": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": section({"duration": POSITIVE, "seed": NON_NEGATIVE_INT}),
        },
        "subject": {"type": "object"},
        "objects": {
            "type": "object",
            "required": ["names", "visible_before", "postures"],
            "additionalProperties": False,
            "properties": {
                "names": {"type": "array", "minItems": 1, "items": NAME},
                "visible_before": NON_NEGATIVE,
                "postures": {"type": "object", "additionalProperties": _POSTURE},
            },
        },
        "myo": {
            "type": "object",
            "additionalProperties": False,
            "required": ["rate", "pods", "sources", "volts_per_count", "crosstalk", "noise"],
            "properties": {
                "rate": POSITIVE,
                "pods": {"type": "integer", "minimum": 2, "maximum": 16},
                "sources": {
                    "type": "object",
                    "minProperties": 1,
                    "additionalProperties": POSITIVE_INT,
                },
                "volts_per_count": POSITIVE,
                "crosstalk": FRACTION,
                "noise": NON_NEGATIVE,
            },
        },
        "camera": {
            "type": "object",
            "required": ["rate", "width", "height"],
            "additionalProperties": False,
            "properties": {
                "rate": POSITIVE,
                "width": {"type": "integer", "minimum": 8},
                "height": {"type": "integer", "minimum": 8},
            },
        },
        "topics": {
            "type": "object",
            "required": ["myo_emg", "joint_states", "targets", "scene", "vision"],
            "additionalProperties": {"type": "string", "pattern": "^/"},
        },
    },
}


def _postures_for_every_object(data: Any):
    from bento_common.validation import Problem

    objects = data.get("objects") if isinstance(data, dict) else None
    if not isinstance(objects, dict):
        return
    postures = objects.get("postures") if isinstance(objects.get("postures"), dict) else {}
    for k, name in enumerate(objects.get("names") or []):
        if isinstance(name, str) and name not in postures:
            yield Problem(("objects", "names", k), f"{name!r} has no posture in objects.postures")
        if name == NONE:
            yield Problem(("objects", "names", k), "'none' is the name of seeing no object")


def check_task(data: Mapping[str, Any], source: str | None = None) -> None:
    check(data, SCHEMA, (_postures_for_every_object,), source=source, what="object task")


@dataclass
class ObjectSession:
    """A subject session plus what the camera and the Myo saw (times in s from the session's start)."""

    session: Session
    trial_objects: list
    scene_time: np.ndarray
    scene_object: list  # per scene sample: an object name or "none"
    scene_approach: np.ndarray
    myo_time: np.ndarray
    myo: np.ndarray  # (n, pods) int16 raw counts


class ObjectTaskSubject(VirtualSubject):
    """The virtual subject doing the three-object task of ``task`` (config/object_task.yaml)."""

    def __init__(
        self, config: Mapping[str, Any], lfd_config: Mapping[str, Any], task: Mapping[str, Any]
    ) -> None:
        super().__init__(config, lfd_config)
        self.task = task
        self.names = list(task["objects"]["names"])
        self._schedule_used: Schedule | None = None
        self._objects: list = []

    def _schedule(self, duration: float, rng: np.random.Generator) -> Schedule:
        schedule = super()._schedule(duration, rng)
        n = len(schedule.starts)
        order: list = []
        while len(order) < n:
            order.extend(rng.permutation(self.names).tolist())
        self._objects = order[:n]
        nominal = self.config["task"]["postures"]
        grasp = self.task["objects"]["postures"]
        for joint in LEARNED_JOINTS:
            p = schedule.postures[joint]
            variation = p["flexed"] - float(nominal[joint]["flexed"])
            p["flexed"] = np.array([grasp[o][joint] for o in self._objects]) + variation
        self._schedule_used = schedule
        return schedule

    def synthesize_task(self, seed: int | None = None) -> ObjectSession:
        session = self.synthesize(seed)
        schedule = self._schedule_used
        if schedule is None:
            raise RuntimeError("the subject did not build a schedule")
        camera = self.task["camera"]
        scene_t = np.arange(int(np.floor(session.duration * float(camera["rate"])))) / float(camera["rate"])
        objects, approach = self.scene(schedule, scene_t)
        myo_t, myo = self.myo(session, int(self.config["session"]["seed"] if seed is None else seed))
        return ObjectSession(session, list(self._objects), scene_t, objects, approach, myo_t, myo)

    def scene(self, schedule: Schedule, t: np.ndarray) -> tuple:
        """(object per time, approach per time) as the camera sees the trials."""
        f_flex, f_top, f_ext, _ = schedule.fractions
        before = float(self.task["objects"]["visible_before"])
        objects = [NONE] * t.size
        for i, (start, period) in enumerate(zip(schedule.starts, schedule.periods)):
            end = start + (f_flex + f_top + f_ext) * period
            for k in np.nonzero((t >= start - before) & (t < end))[0]:
                objects[k] = self._objects[i]
        angle, _ = schedule.elbow(t)
        trial = np.clip(np.searchsorted(schedule.starts, t, side="right") - 1, 0, len(schedule.starts) - 1)
        approach = np.clip((angle - schedule.extended) / schedule.amplitudes[trial], 0.0, 1.0)
        return objects, approach

    def myo(self, session: Session, seed: int) -> tuple:
        """(times, (n, pods) int16 counts): the subject's EMG as the Myo's raw stream."""
        myo = self.task["myo"]
        step = session.emg_rate / float(myo["rate"])
        if abs(step - round(step)) > 1e-9:
            raise ConfigError([f"myo.rate {myo['rate']} must divide the EMG rate {session.emg_rate}"])
        index = np.arange(0, session.emg.shape[0], round(step))
        emg = session.emg[index].astype(np.float64)
        pods = int(myo["pods"])
        sources = {int(p): int(s) for p, s in myo["sources"].items()}
        bad = [p for p in sources if not 1 <= p <= pods] + [
            s for s in sources.values() if s not in session.emg_sensor_ids
        ]
        if bad:
            raise ConfigError([f"myo.sources: {bad} are not pods 1-{pods} or sensors of the session"])
        volts = np.zeros((index.size, pods))
        for pod, sensor in sources.items():
            volts[:, pod - 1] = emg[:, session.emg_sensor_ids.index(sensor)]
        mixed = volts[:, [p - 1 for p in sources]].mean(axis=1)
        rng = np.random.default_rng([seed, 8])  # a stream of its own: the session's draws stay as they were
        for pod in range(1, pods + 1):
            if pod not in sources:
                volts[:, pod - 1] = float(myo["crosstalk"]) * mixed
        counts = volts / float(myo["volts_per_count"]) + float(myo["noise"]) * rng.standard_normal(
            volts.shape
        )
        return index / session.emg_rate, np.clip(np.round(counts), -128, 127).astype(np.int16)
