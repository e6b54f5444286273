"""Writing a synthesized session as a bag with the record phase's topics and types.

Batches are stamped and recorded as the Trigno driver does, so a synthesized bag reads like a recorded
one; :mod:`acrl_lfd.demonstrations.bags` reads both.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.messages import message_class
from acrl_lfd.subject.virtual_subject import Session
from bento_common.files import atomic_output


def stamp(seconds: float) -> Any:
    """A message time (genpy) of ``seconds``."""
    import genpy

    return genpy.Time.from_sec(seconds)


def _batches(cls: Any, samples: np.ndarray, frame: int, rate: float, ids: bytes, t0: float,
             **fields: Any) -> list:
    """Trigno batches of ``frame`` samples: (time their last sample arrived, message), in order; each is
    stamped with the time of its first sample, as the Trigno driver does."""
    out = []
    for k in range(samples.shape[0] // frame):
        msg = cls()
        first = k * frame
        msg.header.seq = k
        msg.header.stamp = stamp(t0 + first / rate)
        msg.header.frame_id = "trigno"
        msg.rate = rate
        msg.first_sample = first
        msg.sensor_ids = ids
        msg.samples = frame
        msg.data = samples[first : first + frame].ravel()
        for name, value in fields.items():
            setattr(msg, name, value)
        out.append((t0 + (first + frame) / rate, msg))
    return out


def joint_state_messages(times: np.ndarray, names: Sequence[str], positions: np.ndarray,
                         velocities: np.ndarray | None, t0: float) -> list:
    """JointState messages at ``times`` [s after t0]: (time, message), in order."""
    joint_state = message_class("sensor_msgs/JointState")
    out = []
    for k in range(times.size):
        msg = joint_state()
        msg.header.seq = k
        msg.header.stamp = stamp(t0 + float(times[k]))
        msg.name = list(names)
        msg.position = positions[k].tolist()
        msg.velocity = [] if velocities is None else velocities[k].tolist()
        out.append((t0 + float(times[k]), msg))
    return out


def write_session(
    session: Session,
    path: str,
    topics: Mapping[str, str],
    compression: str = "bz2",
) -> dict[str, int]:
    """Write ``session`` as a bag with the record phase's topics and types; returns messages per topic.

    Batches are stamped with the time of their first sample and recorded when their last sample has
    arrived, as the Trigno driver does.
    """
    t0 = session.start_time
    emg = _batches(
        message_class("delsys_trigno/EmgBatch"), session.emg, session.emg_frame_samples, session.emg_rate,
        bytes(session.emg_sensor_ids), t0, units="V",
    )  # fmt: skip
    aux = _batches(
        message_class("delsys_trigno/AuxBatch"), session.aux, session.aux_frame_samples, session.aux_rate,
        bytes(session.aux_sensor_ids), t0, channel_names=list(session.aux_channel_names),
        units=["1"] * len(session.aux_channel_names),
    )  # fmt: skip
    streams = [
        (topics["emg"], emg),
        (topics["imu"], aux),
        (topics["glove"],
         joint_state_messages(session.glove_times, session.glove_names, session.glove, None, t0)),
        (topics["targets"],
         joint_state_messages(session.target_times, session.target_names, session.targets, None, t0)),
        (topics["joint_states"], joint_state_messages(session.joint_state_times, session.joint_names,
                                               session.joint_positions, session.joint_velocities, t0)),
    ]
    return write_streams(path, streams, compression)


def write_streams(path: str, streams: Sequence[tuple[str, list]],
                  compression: str = "bz2") -> dict[str, int]:
    """Write ``(topic, [(receive time, message), ...])`` streams as one bag, in time order (at one time,
    in the order of the streams); returns messages per topic."""
    import rosbag

    records = [(t, order, topic, msg) for order, (topic, msgs) in enumerate(streams) for t, msg in msgs]
    records.sort(key=lambda r: (r[0], r[1]))
    counts: dict[str, int] = {}
    with atomic_output(path, ".bag") as partial, rosbag.Bag(partial, "w", compression=compression) as bag:
        for when, _, topic, msg in records:
            bag.write(topic, msg, stamp(when))
            counts[topic] = counts.get(topic, 0) + 1
    return counts
