"""trigno: Delsys Trigno EMG and inertial data from the Trigno Control Utility, as ROS topics.

Publishes /trigno/emg (EmgBatch, V), /trigno/acc and /trigno/imu (AuxBatch), /diagnostics; serves ~query.
"""

from __future__ import annotations

import contextlib
import threading

import rospy
from diagnostic_msgs.msg import DiagnosticArray

from bento_common.diagnostics import to_diagnostic_array
from bento_common.nodes.run import run_node
from bento_common.validation import ConfigError
from delsys_trigno.client.settings import DEFAULTS, from_params
from delsys_trigno.client.status import StatusReport
from delsys_trigno.client.stream import Batcher
from delsys_trigno.client.streamer import TrignoStreamer
from delsys_trigno.layout import ColumnSet, session_columns
from delsys_trigno.msg import AuxBatch, EmgBatch
from delsys_trigno.srv import Query, QueryResponse


class TrignoNode:
    def __init__(self) -> None:
        params = rospy.get_param("~", {})
        ports_param = params.pop("ports_param", DEFAULTS["ports_param"])
        ports_timeout = params.pop("ports_timeout", DEFAULTS["ports_timeout"])
        if ports_param:
            params.update(wait_for_ports(str(ports_param), float(ports_timeout)))
        self.config, self.options = from_params(params, rospy.get_name())
        self.emg_pub = rospy.Publisher("/trigno/emg", EmgBatch, queue_size=100)
        self.acc_pub = rospy.Publisher("/trigno/acc", AuxBatch, queue_size=100)
        self.imu_pub = rospy.Publisher("/trigno/imu", AuxBatch, queue_size=100)
        self.diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=10)
        self._lock = threading.Lock()
        self._columns: dict = {}
        self._batchers = {
            "emg": Batcher(self.options.emg_batch_size),
            "im_emg": Batcher(self.options.emg_batch_size),
            "acc": Batcher(self.options.aux_batch_size),
            "im_aux": Batcher(self.options.aux_batch_size),
        }
        self.streamer = TrignoStreamer(self.config, self.on_samples, self.on_state, self.on_session)
        self.report = StatusReport(self.streamer)
        rospy.Service("~query", Query, self.on_query)
        rospy.Timer(rospy.Duration(self.options.diagnostics_period), lambda _: self.publish_diagnostics())
        rospy.on_shutdown(self.shutdown)
        self.streamer.start()

    def on_session(self, session) -> None:
        paired = {n: s.paired for n, s in session.sensors.items()}
        modes = {n: s.mode for n, s in session.sensors.items()}
        sensors, columns = session_columns(self.options.sensors, paired, modes)
        with self._lock:
            self._columns = columns
        described = ", ".join(f"{n}:{s.type or '-'}/{s.mode}" for n, s in session.sensors.items() if s.paired)
        rospy.loginfo(
            "trigno: %s; paired sensors (type/mode) %s; publishing sensors %s; streams %s",
            session.banner,
            described or "none",
            sensors,
            sorted(session.streams),
        )

    def on_state(self, state: str, detail: str) -> None:
        text = f"trigno: {state}" + (f" ({detail})" if detail else "")
        if state in ("disconnected", "stalled"):
            rospy.logwarn(text)
        else:
            rospy.loginfo(text)
        self.publish_diagnostics()

    def on_samples(self, stream: str, first: int, rows, stamp: float, missed: int) -> None:
        if missed:
            rospy.logwarn("trigno: %d %s samples missing before sample %d", missed, stream, first)
        with self._lock:
            columns = self._columns.get(stream)
        if columns is None or not len(columns):
            return
        tracker = self.streamer.trackers[stream]
        for batch_first, batch in self._batchers[stream].add(first, rows):
            self.publish(
                stream, columns, batch_first, columns.take(batch), tracker.stamp(batch_first), tracker.rate
            )

    def publish(self, stream: str, columns: ColumnSet, first: int, data, stamp: float, rate: float) -> None:
        if stream in ("emg", "im_emg"):
            msg = EmgBatch(units="V")
            pub = self.emg_pub
        else:
            msg = AuxBatch(channel_names=columns.names, units=columns.units)
            pub = self.acc_pub if stream == "acc" else self.imu_pub
        msg.header.stamp = rospy.Time.from_sec(stamp)
        msg.header.frame_id = self.options.frame_id
        msg.rate = rate
        msg.first_sample = first
        msg.sensor_ids = columns.sensor_ids
        msg.samples = len(data)
        msg.data = data.ravel().tolist()
        pub.publish(msg)

    def on_query(self, req) -> QueryResponse:
        success, reply = self.streamer.query(req.command)
        if not success:
            rospy.logwarn("trigno: query %r: %s", req.command, reply)
        return QueryResponse(success=success, reply=reply)

    def publish_diagnostics(self) -> None:
        array = to_diagnostic_array(self.report(rospy.get_time()), rospy.Time.now())
        with contextlib.suppress(rospy.ROSException):
            self.diag_pub.publish(array)

    def shutdown(self) -> None:
        rospy.loginfo("trigno: stopping (STOP, closing sockets)")
        self.streamer.stop()


def wait_for_ports(name: str, timeout: float) -> dict:
    """Ports published by an emulator that bound free ones (trigno_sim's ~bound_ports)."""
    deadline = rospy.Time.now() + rospy.Duration(timeout)
    while not rospy.is_shutdown():
        if rospy.has_param(name):
            ports = rospy.get_param(name)
            rospy.loginfo("trigno: ports from %s: %s", name, ports)
            return dict(ports)
        if rospy.Time.now() > deadline:
            raise ConfigError([f"parameter {name} with the ports did not appear within {timeout:.0f} s"])
        rospy.sleep(0.1)
    raise ConfigError(["shut down while waiting for the ports"])


def main() -> None:
    run_node("trigno", TrignoNode)
