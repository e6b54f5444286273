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


def _stamp(seconds: float) -> Any:
    import genpy

    return genpy.Time.from_sec(seconds)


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
    import rosbag

    emg_batch = message_class("delsys_trigno/EmgBatch")
    aux_batch = message_class("delsys_trigno/AuxBatch")
    joint_state = message_class("sensor_msgs/JointState")
    t0 = session.start_time

    # records: (receive time, order, topic, message)
    def batches(cls: Any, samples: np.ndarray, frame: int, rate: float, ids: bytes, **fields: Any) -> list:
        """Trigno batches of ``frame`` samples: (time their last sample arrived, message), in order."""
        out = []
        for k in range(samples.shape[0] // frame):
            msg = cls()
            first = k * frame
            msg.header.seq = k
            msg.header.stamp = _stamp(t0 + first / rate)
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

    emg = batches(
        emg_batch, session.emg, session.emg_frame_samples, session.emg_rate, bytes(session.emg_sensor_ids),
        units="V",
    )  # fmt: skip
    aux = batches(
        aux_batch, session.aux, session.aux_frame_samples, session.aux_rate, bytes(session.aux_sensor_ids),
        channel_names=list(session.aux_channel_names), units=["1"] * len(session.aux_channel_names),
    )  # fmt: skip
    records = [(t, 0, topics["emg"], msg) for t, msg in emg] + [(t, 1, topics["imu"], msg) for t, msg in aux]

    def joint_states(
        topic: str,
        times: np.ndarray,
        names: Sequence[str],
        positions: np.ndarray,
        velocities: np.ndarray | None,
        order: int,
    ) -> None:
        for k in range(times.size):
            msg = joint_state()
            msg.header.seq = k
            msg.header.stamp = _stamp(t0 + float(times[k]))
            msg.name = list(names)
            msg.position = positions[k].tolist()
            msg.velocity = [] if velocities is None else velocities[k].tolist()
            records.append((t0 + float(times[k]), order, topic, msg))

    joint_states(topics["glove"], session.glove_times, session.glove_names, session.glove, None, 2)
    joint_states(topics["targets"], session.target_times, session.target_names, session.targets, None, 3)
    joint_states(
        topics["joint_states"],
        session.joint_state_times,
        session.joint_names,
        session.joint_positions,
        session.joint_velocities,
        4,
    )

    records.sort(key=lambda r: (r[0], r[1]))
    counts: dict[str, int] = {}
    with atomic_output(path, ".bag") as partial, rosbag.Bag(partial, "w", compression=compression) as bag:
        for when, _, topic, msg in records:
            bag.write(topic, msg, _stamp(when))
            counts[topic] = counts.get(topic, 0) + 1
    return counts
