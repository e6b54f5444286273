"""Where a mapping's EMG comes from: Delsys Trigno batches or a Thalmic Myo armband's samples.

The mapping maths does not care: both arrive as (samples x channels) arrays whose columns carry a
sensor number. A Trigno batch names its sensors (1-16) and its first sample; a Myo message
(``myo_ros/EmgArray``) is one sample of the 8 pods, which are numbered 1-8 around the armband
(the thesis's Chapter 5 placement: pod 3 over the biceps, pod 8 over the triceps), and its header's
sequence number counts the messages, so a gap in it is a lost sample.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

TRIGNO, MYO = "trigno", "myo"
SOURCE_TYPES = (TRIGNO, MYO)
DEFAULT_TOPICS = {TRIGNO: "/trigno/emg", MYO: "/myo_emg"}
MYO_PODS = 8
MYO_POD_IDS = tuple(range(1, MYO_PODS + 1))
MYO_RAW_RATE = 200.0  # [Hz] the armband's raw and filtered EMG


@dataclass(frozen=True)
class EmgSource:
    type: str = TRIGNO
    topic: str = DEFAULT_TOPICS[TRIGNO]
    rate: float = 0.0  # [Hz] samples per second of a Myo; a Trigno batch carries its own rate

    @classmethod
    def from_config(cls, spec: Mapping[str, Any] | None) -> EmgSource:
        """The ``source`` section of a preset (validated by the schema); none means the Trigno."""
        if not spec:
            return cls()
        kind = spec.get("type", TRIGNO)
        default_rate = MYO_RAW_RATE if kind == MYO else 0.0
        return cls(kind, str(spec.get("topic", DEFAULT_TOPICS[kind])), float(spec.get("rate", default_rate)))

    def to_config(self) -> dict[str, Any]:
        spec: dict[str, Any] = {"type": self.type, "topic": self.topic}
        if self.type == MYO:
            spec["rate"] = self.rate
        return spec


def myo_sample_as_batch(pods: Sequence[int], seq: int) -> tuple[list[float], int, tuple, int]:
    """One Myo EMG message as the loop's batch: (values, samples, sensor ids, first sample index)."""
    if len(pods) != MYO_PODS:
        raise ValueError(f"a Myo EMG sample has {MYO_PODS} pods, got {len(pods)}")
    return [float(v) for v in pods], 1, MYO_POD_IDS, int(seq)
