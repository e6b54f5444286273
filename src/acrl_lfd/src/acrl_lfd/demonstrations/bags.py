"""Demonstration bags: reading the record phase's streams back (acrl_lfd.subject.recording writes them).

Reading never modifies the user's file and never needs the workspace's message classes (rosbag builds
them from the definitions stored in the bag). A bag whose recording was cut off (no index: ``rosbag
record`` was killed, the disk filled) is reindexed in a temporary copy and whatever is readable is used;
the report says so. Samples holding NaN or infinity are skipped and counted in the report.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np


class BagError(RuntimeError):
    """A bag that cannot be used at all; the message says which and why."""


@dataclass
class BagReport:
    """What reading one bag found: message counts, skipped samples, recovery from truncation."""

    path: str
    counts: dict[str, int] = field(default_factory=dict)
    skipped: dict[str, int] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    reindexed: bool = False

    def skip(self, topic: str, count: int, what: str) -> None:
        if count:
            self.skipped[topic] = self.skipped.get(topic, 0) + int(count)
            self.notes.append(f"{topic}: skipped {count} {what} with NaN or infinite values")

    def lines(self) -> list[str]:
        counts = ", ".join(f"{topic} {n}" for topic, n in sorted(self.counts.items()))
        head = f"{self.path}: {counts or 'empty'}"
        return [head] + ["  " + n for n in self.notes]


# ---------------------------------------------------------------------------------------------------------
# Reading


class _OpenBag:
    """A rosbag.Bag for reading, reindexing a temporary copy if the recording was cut off."""

    def __init__(self, path: str, report: BagReport) -> None:
        self.path = path
        self.report = report
        self.bag = None
        self._tmpdir: str | None = None

    def __enter__(self) -> Any:
        import rosbag

        if not os.path.isfile(self.path):
            raise BagError(f"bag {self.path} does not exist")
        try:
            self.bag = rosbag.Bag(self.path, "r")
            return self.bag
        except rosbag.ROSBagUnindexedException:
            pass
        except (rosbag.ROSBagException, OSError, ValueError) as error:
            raise BagError(f"bag {self.path} cannot be read: {error}") from error
        # No index: the recording stopped before rosbag could write it. Reindex a copy.
        self._tmpdir = tempfile.mkdtemp(prefix="acrl_lfd_reindex_")
        copy = os.path.join(self._tmpdir, os.path.basename(self.path))
        shutil.copyfile(self.path, copy)
        problem = None
        try:
            with rosbag.Bag(copy, "a", allow_unindexed=True) as bag:
                for _ in bag.reindex():
                    pass
        except Exception as error:  # a damaged last chunk stops the reindex; what came before is kept
            problem = error
        try:
            self.bag = rosbag.Bag(copy, "r")
        except Exception as error:
            self._cleanup()
            raise BagError(
                f"bag {self.path} is unindexed (cut-off recording?) and could not be recovered: "
                f"{problem or error}"
            ) from error
        self.report.reindexed = True
        self.report.notes.append(
            "the bag is unindexed (the recording was cut off); a temporary copy was reindexed and "
            f"{self.bag.get_message_count()} readable messages are used"
            + ("" if problem is None else f" (reindex stopped: {problem})")
        )
        return self.bag

    def _cleanup(self) -> None:
        if self._tmpdir is not None:
            shutil.rmtree(self._tmpdir, ignore_errors=True)
            self._tmpdir = None

    def __exit__(self, *exc: Any) -> None:
        if self.bag is not None:
            self.bag.close()
        self._cleanup()


@dataclass
class Streams:
    """The record phase's streams from one bag, as arrays on the bag's own clock [s]."""

    emg_time: np.ndarray  # (samples,) time of each EMG sample
    emg: np.ndarray  # (samples, sensors) for ``emg_sensors``, [V]
    emg_sensors: list[int]
    joint_time: np.ndarray
    joint_names: list[str]
    joint_position: np.ndarray  # (n, joints) NaN where a message lacked the joint
    joint_velocity: np.ndarray  # (n, joints) NaN where a message carried no velocity
    target_time: np.ndarray
    target_names: list[str]
    target: np.ndarray
    glove_time: np.ndarray
    glove_names: list[str]
    glove: np.ndarray
    imu_time: np.ndarray
    imu_quaternion: np.ndarray  # (n, 4) w, x, y, z of ``imu_sensor``
    report: BagReport


def _header_time(msg: Any, receive: Any) -> float:
    stamp = msg.header.stamp
    return stamp.to_sec() if (stamp.secs or stamp.nsecs) else receive.to_sec()


def sensor_ids(value: Any) -> list[int]:
    """A uint8[] field as ints (genpy gives bytes on Python 3, str on Python 2 era bags)."""
    if isinstance(value, str):
        return [ord(c) for c in value]
    return (
        [int(v) for v in bytearray(value)]
        if isinstance(value, (bytes, bytearray))
        else [int(v) for v in value]
    )


def quaternion_columns(ids: Sequence[int], names: Sequence[str], sensor: int) -> list[int] | None:
    """Columns of ``sensor``'s quat_w, quat_x, quat_y, quat_z in an AuxBatch, or None if it lacks one."""
    cols = []
    for channel in ("quat_w", "quat_x", "quat_y", "quat_z"):
        match = [i for i, (s, c) in enumerate(zip(ids, names)) if s == sensor and c == channel]
        if not match:
            return None
        cols.append(match[0])
    return cols


def _joint_table(messages: list[Any], names: Sequence[str], attribute: str) -> tuple:
    """(n, names) values of a JointState field by joint name, and a mask of which were present."""
    table = np.full((len(messages), len(names)), np.nan)
    present = np.zeros(table.shape, dtype=bool)
    for k, msg in enumerate(messages):
        values = getattr(msg, attribute)
        if len(values) != len(msg.name):
            continue
        where = {n: i for i, n in enumerate(msg.name)}
        for j, name in enumerate(names):
            i = where.get(name)
            if i is not None:
                table[k, j] = values[i]
                present[k, j] = True
    return table, present


def _emg_block(msg: Any, when: Any, topic: str, sensors: list[int], path: str,
               report: BagReport) -> tuple[np.ndarray, np.ndarray] | None:
    """An EmgBatch's sample times and its ``sensors``' columns, or None (malformed: skipped, noted)."""
    ids = sensor_ids(msg.sensor_ids)
    n = int(msg.samples)
    data = np.asarray(msg.data, dtype=np.float64)
    if n <= 0 or len(ids) == 0 or data.size != n * len(ids) or not msg.rate > 0:
        report.notes.append(f"{topic}: skipped a malformed batch at {when.to_sec():.3f} s")
        return None
    missing = [s for s in sensors if s not in ids]
    if missing:
        raise BagError(f"{path}: {topic} carries no EMG sensors {missing} (it has {ids})")
    block = data.reshape(n, len(ids))[:, [ids.index(s) for s in sensors]]
    return _header_time(msg, when) + np.arange(n) / float(msg.rate), block


def _imu_block(msg: Any, when: Any, topic: str, imu_sensor: int,
               report: BagReport) -> tuple[np.ndarray, np.ndarray] | None:
    """An AuxBatch's sample times and the training wrist's quaternion columns, or None (malformed:
    skipped and noted; not that sensor's orientation: skipped)."""
    ids = sensor_ids(msg.sensor_ids)
    names = list(msg.channel_names)
    n = int(msg.samples)
    data = np.asarray(msg.data, dtype=np.float64)
    if n <= 0 or data.size != n * len(ids) or len(names) != len(ids):
        report.notes.append(f"{topic}: skipped a malformed batch at {when.to_sec():.3f} s")
        return None
    cols = quaternion_columns(ids, names, imu_sensor)
    if cols is None:
        return None  # not an orientation batch of the training-wrist sensor
    return _header_time(msg, when) + np.arange(n) / float(msg.rate), data.reshape(n, len(ids))[:, cols]


def _stacked(blocks: list[tuple[np.ndarray, np.ndarray]], width: int, topic: str, what: str,
             report: BagReport) -> tuple[np.ndarray, np.ndarray]:
    """The batches' samples in time order, those with non-finite values or times skipped (reported)."""
    if not blocks:
        return np.zeros(0), np.zeros((0, width))
    t = np.concatenate([times for times, _ in blocks])
    x = np.concatenate([rows for _, rows in blocks], axis=0)
    good = np.isfinite(x).all(axis=1) & np.isfinite(t)
    report.skip(topic, int((~good).sum()), what)
    t, x = t[good], x[good]
    order = np.argsort(t, kind="stable")
    return t[order], x[order]


def _joint_stream(msgs: list[Any], times: list[float], names: Sequence[str], topic: str, report: BagReport,
                  velocity: bool = False) -> list[np.ndarray]:
    """Times and positions (and velocities) of the JointState messages that carry every one of ``names``
    with finite values, in time order; the others skipped and reported."""
    t = np.asarray(times, dtype=np.float64)
    pos, present = _joint_table(msgs, names, "position")
    vel = _joint_table(msgs, names, "velocity")[0] if velocity else None
    lacking = ~present.all(axis=1)
    if msgs and lacking.any():
        report.notes.append(f"{topic}: skipped {int(lacking.sum())} messages without all of {list(names)}")
    bad = ~lacking & (~np.isfinite(pos).all(axis=1) | ~np.isfinite(t))
    report.skip(topic, int(bad.sum()), "messages")
    keep = ~lacking & ~bad
    order = np.argsort(t[keep], kind="stable")
    out = [t[keep][order], pos[keep][order]]
    if velocity:
        out.append(vel[keep][order])
    return out


def read_streams(
    path: str,
    topics: Mapping[str, str],
    emg_sensors: Sequence[int],
    imu_sensor: int,
    joint_names: Sequence[str],
    target_names: Sequence[str],
    glove_names: Sequence[str],
) -> Streams:
    """Read the streams the learning pipeline uses from one bag; bad samples are skipped and reported."""
    report = BagReport(path=path)
    wanted = {topics[k]: k for k in ("emg", "imu", "glove", "joint_states", "targets")}
    emg_blocks: list = []
    imu_blocks: list = []
    messages: dict = {"joint_states": ([], []), "targets": ([], []), "glove": ([], [])}  # (msgs, times)
    emg_sensors = [int(s) for s in emg_sensors]
    with _OpenBag(path, report) as bag:
        try:
            for topic, msg, when in bag.read_messages(topics=list(wanted)):
                kind = wanted[topic]
                report.counts[topic] = report.counts.get(topic, 0) + 1
                if kind == "emg":
                    block = _emg_block(msg, when, topic, emg_sensors, path, report)
                    if block is not None:
                        emg_blocks.append(block)
                elif kind == "imu":
                    block = _imu_block(msg, when, topic, imu_sensor, report)
                    if block is not None:
                        imu_blocks.append(block)
                else:
                    msgs, times = messages[kind]
                    msgs.append(msg)
                    times.append(_header_time(msg, when))
        except BagError:
            raise
        except Exception as error:  # a damaged chunk ends the readable part; what came before is kept
            report.notes.append(f"reading stopped early at a damaged record: {error}")
    emg_time, emg = _stacked(emg_blocks, len(emg_sensors), topics["emg"], "EMG samples", report)
    imu_time, imu = _stacked(imu_blocks, 4, topics["imu"], "orientation samples", report)
    joint_time, joint_position, joint_velocity = _joint_stream(
        *messages["joint_states"], joint_names, topics["joint_states"], report, velocity=True
    )
    target_time, target = _joint_stream(*messages["targets"], target_names, topics["targets"], report)
    glove_time, glove = _joint_stream(*messages["glove"], glove_names, topics["glove"], report)
    return Streams(
        emg_time=emg_time, emg=emg, emg_sensors=emg_sensors,
        joint_time=joint_time, joint_names=list(joint_names), joint_position=joint_position,
        joint_velocity=joint_velocity,
        target_time=target_time, target_names=list(target_names), target=target,
        glove_time=glove_time, glove_names=list(glove_names), glove=glove,
        imu_time=imu_time, imu_quaternion=imu,
        report=report,
    )


# ---------------------------------------------------------------------------------------------------------
# Split recordings

_CHUNK = re.compile(r"^(?P<base>.*)_(?P<index>\d+)\.bag$")


def recordings(paths: Sequence[str]) -> list[list[str]]:
    """The bags grouped into recordings: consecutive split chunks of one ``rosbag record --split``
    (``NAME_0.bag``, ``NAME_1.bag``, ...) are one recording; any other bag is one by itself."""
    groups: list[list[str]] = []
    for path in paths:
        match = _CHUNK.match(path)
        previous = _CHUNK.match(groups[-1][-1]) if groups else None
        if match and previous and previous["base"] == match["base"] and (
            int(match["index"]) == int(previous["index"]) + 1
        ):
            groups[-1].append(path)
        else:
            groups.append([path])
    return groups


def merge_streams(parts: Sequence[Streams]) -> Streams:
    """The chunks of one recording as one set of streams (each stream in time order across chunks)."""
    if len(parts) == 1:
        return parts[0]
    report = BagReport(path=" + ".join(p.report.path for p in parts))
    for part in parts:
        for topic, n in part.report.counts.items():
            report.counts[topic] = report.counts.get(topic, 0) + n
        for topic, n in part.report.skipped.items():
            report.skipped[topic] = report.skipped.get(topic, 0) + n
        report.notes.extend(f"{part.report.path}: {note}" for note in part.report.notes)
        report.reindexed |= part.report.reindexed

    def joined(name: str, time_name: str) -> tuple:
        times = np.concatenate([getattr(p, time_name) for p in parts])
        values = np.concatenate([getattr(p, name) for p in parts], axis=0)
        order = np.argsort(times, kind="stable")
        return times[order], values[order]

    first = parts[0]
    emg_time, emg = joined("emg", "emg_time")
    joint_time, joint_position = joined("joint_position", "joint_time")
    _, joint_velocity = joined("joint_velocity", "joint_time")
    target_time, target = joined("target", "target_time")
    glove_time, glove = joined("glove", "glove_time")
    imu_time, imu = joined("imu_quaternion", "imu_time")
    return Streams(
        emg_time=emg_time, emg=emg, emg_sensors=first.emg_sensors, joint_time=joint_time,
        joint_names=first.joint_names, joint_position=joint_position, joint_velocity=joint_velocity,
        target_time=target_time, target_names=first.target_names, target=target, glove_time=glove_time,
        glove_names=first.glove_names, glove=glove, imu_time=imu_time, imu_quaternion=imu, report=report,
    )  # fmt: skip
