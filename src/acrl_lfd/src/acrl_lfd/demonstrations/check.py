"""Right after a recording: is the demonstration complete, and can ``train`` learn from it?

Per topic: its type, messages, rate and gaps (silences longer than lfd.yaml's ``alignment.max_gap``), on
the bag's receive clock across all the chunks of a split recording. Then the bags go through
:func:`acrl_lfd.demonstrations.dataset.load_dataset` exactly as ``train`` reads them, and its notes are
given; the demonstration is usable when that gives data (``train`` would refuse it otherwise).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.demonstrations.bags import BagError, BagReport, _OpenBag, recordings
from acrl_lfd.demonstrations.dataset import load_dataset


@dataclass
class TopicSummary:
    topic: str
    type: str
    times: list = field(default_factory=list)  # receive times [s]

    @property
    def count(self) -> int:
        return len(self.times)

    @property
    def span(self) -> float:
        return float(self.times[-1] - self.times[0]) if self.count > 1 else 0.0

    @property
    def rate(self) -> float:
        """Messages per second over the topic's span."""
        return (self.count - 1) / self.span if self.span > 0 else 0.0

    def gaps(self, max_gap: float) -> list[tuple[float, float]]:
        """(start [s from the recording's start is the caller's], length [s]) of each silence > max_gap."""
        t = np.asarray(self.times)
        if t.size < 2:
            return []
        step = np.diff(t)
        where = np.flatnonzero(step > max_gap)
        return [(float(t[i]), float(step[i])) for i in where]

    @property
    def longest_silence(self) -> float:
        return float(np.max(np.diff(self.times))) if self.count > 1 else 0.0


@dataclass
class CheckResult:
    start: float  # first message's receive time [s]
    topics: dict[str, TopicSummary]
    expected: list[str]  # the topics train reads (lfd.yaml's topics)
    max_gap: float
    notes: list[str]  # reading notes (reindexed chunks) and train's notes
    usable: bool
    duration: float = 0.0  # [s] of aligned learning data train would use
    problems: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)  # usable, but short of what the study asks

    def lines(self) -> list[str]:
        width = max([len(t) for t in self.topics] + [len(t) for t in self.expected] + [5])
        out = [f"{'topic':<{width}}  {'type':<30} {'messages':>8} {'rate [Hz]':>9} {'gaps':>5} "
               f"{'longest silence [s]':>19}"]
        for topic in [*self.expected, *sorted(set(self.topics) - set(self.expected))]:
            summary = self.topics.get(topic)
            if summary is None:
                out.append(f"{topic:<{width}}  {'(absent)':<30} {0:>8}")
                continue
            gaps = summary.gaps(self.max_gap)
            out.append(f"{topic:<{width}}  {summary.type:<30} {summary.count:>8} {summary.rate:>9.1f} "
                       f"{len(gaps):>5} {summary.longest_silence:>19.3f}")
            for start, length in gaps[:5]:
                out.append(f"{'':<{width}}    gap of {length:.2f} s at {start - self.start:.2f} s")
            if len(gaps) > 5:
                out.append(f"{'':<{width}}    ... {len(gaps) - 5} more gaps")
        if self.notes:
            out.append("train's notes:")
            out.extend("  " + line for note in self.notes for line in note.splitlines())
        if self.usable:
            out.append(f"usable by train: yes, {self.duration:.1f} s of aligned learning data")
            out.extend("  warning: " + w for w in self.warnings)
        else:
            out.append("usable by train: NO")
            out.extend("  " + p for p in self.problems)
        return out


def summarize_topics(paths: Sequence[str]) -> tuple[dict[str, TopicSummary], list[str]]:
    """Every topic's receive times across the bags (chunks in order); notes on truncated chunks.

    Raises BagError for a bag that does not exist or cannot be read at all.
    """
    topics: dict[str, TopicSummary] = {}
    notes: list[str] = []
    for recording in recordings(paths):
        for path in recording:
            report = BagReport(path=path)
            with _OpenBag(path, report) as bag:
                info = bag.get_type_and_topic_info().topics
                for topic, entry in info.items():
                    topics.setdefault(topic, TopicSummary(topic, entry.msg_type))
                try:
                    for topic, _, when in bag.read_messages(raw=True):
                        topics[topic].times.append(when.to_sec())
                except Exception as error:  # a damaged record ends the readable part
                    notes.append(f"{path}: reading stopped early at a damaged record: {error}")
            notes.extend(f"{path}: {note}" for note in report.notes)
    for summary in topics.values():
        summary.times.sort()
    return topics, notes


def check_demonstration(paths: Sequence[str], config: Mapping[str, Any]) -> CheckResult:
    """The per-topic summary and train's verdict on ``paths``; BagError if a bag cannot be opened."""
    topics, notes = summarize_topics(paths)
    max_gap = float(config["alignment"]["max_gap"])
    expected = [config["topics"][k] for k in ("emg", "imu", "glove", "joint_states", "targets")]
    starts = [s.times[0] for s in topics.values() if s.times]
    result = CheckResult(start=min(starts) if starts else 0.0, topics=topics, expected=expected,
                         max_gap=max_gap, notes=notes, usable=False)
    try:
        dataset = load_dataset(list(paths), config)
    except BagError as error:
        result.problems.append(str(error).splitlines()[0])
        result.notes.extend(line.strip() for line in str(error).splitlines()[1:])
        return result
    result.notes.extend(dataset.notes)
    result.usable = len(dataset) > 0
    result.duration = dataset.duration
    minimum = float(config["alignment"]["min_duration"])
    if result.usable and result.duration < minimum:
        result.warnings.append(f"only {result.duration:.1f} s of learning data, less than the {minimum:g} s "
                               "of alignment.min_duration (the study records at least 5 minutes)")
    return result
