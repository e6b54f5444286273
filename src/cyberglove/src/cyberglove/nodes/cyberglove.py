"""cyberglove: glove joint states from a cyberglove_server (or a glove on a local serial port).

Publishes <prefix>/raw/joint_states (normalised readings 0..1) and <prefix>/calibrated/joint_states
(rad), both sensor_msgs/JointState with the G_* names, stamped from the glove clock; /diagnostics.
"""

from __future__ import annotations

import contextlib
import threading

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from bento_common.diagnostics import to_diagnostic_array
from bento_common.nodes.run import run_node
from bento_common.ports import serial_lock
from cyberglove.bridge.client import BridgeClient, ClientSettings
from cyberglove.calibration import CalibrationError, load_calibration
from cyberglove.clock import ClockMapper
from cyberglove.glove.feed import GloveFeed
from cyberglove.glove.reader import ReaderSettings
from cyberglove.health import StreamHealth
from cyberglove.sample import CONDITION_NAMES, GLOVE_OK, NO_GLOVE
from cyberglove.settings import node_settings


class CybergloveNode:
    def __init__(self) -> None:
        self.settings = s = node_settings(rospy.get_param("~", {}), rospy.get_name())
        self.raw_pub = rospy.Publisher(f"{s.prefix}/raw/joint_states", JointState, queue_size=10)
        self.calibrated_pub = rospy.Publisher(f"{s.prefix}/calibrated/joint_states", JointState,
                                              queue_size=10)
        self.diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=10)
        self.clock = ClockMapper()
        self._lock = threading.Lock()
        self.names: list = []
        if s.source == "bridge":
            hardware = f"{s.host}:{s.port_file or s.port}"
            client_settings = ClientSettings(s.host, s.port, s.duration, s.port_file,
                                             receive_timeout=s.receive_timeout, retry_max=s.retry_max)
            self.client = BridgeClient(client_settings, self.on_record, self.on_event)
            self.feed = None
        else:
            hardware = s.serial_port
            self.client = None
            self.feed = GloveFeed(ReaderSettings(s.serial_port, s.baud_rate, s.glove_rate, s.glove_mode,
                                                 s.status_byte), load_calibration(s.calibration),
                                  self.on_glove_sample, self.on_condition, lambda info: self.on_event(
                                      "session", f"{info.sensors} sensors at {1.0 / info.period:g} Hz"),
                                  holder=serial_lock.holder)
        self.health = StreamHealth("cyberglove: glove stream", hardware, s.expected_rate, s.stale_timeout,
                                   error_window=s.sample_error_window)
        rospy.Timer(rospy.Duration(s.diagnostics_period), lambda _: self.publish_diagnostics())
        rospy.on_shutdown(self.shutdown)
        (self.client or self.feed).start()
        rospy.loginfo("cyberglove: reading from %s (%s)", hardware, s.source)

    # -- samples ------------------------------------------------------------------------------------------

    def on_record(self, record, arrival: float) -> None:
        if not self.names:
            self.names = list(self.client.info.get("sensors", []))
        self.publish(record.glove_time, arrival, record.raw, record.angles)

    def on_glove_sample(self, sample) -> None:
        self.names = list(self.feed.names)
        self.publish(sample.time, rospy.get_time(), sample.raw, sample.angles)

    def publish(self, glove_time: float, arrival: float, raw, angles) -> None:
        with self._lock:
            stamp = rospy.Time.from_sec(self.clock.stamp(glove_time, arrival))
            self.health.sample(rospy.get_time())
        for pub, values in ((self.raw_pub, raw), (self.calibrated_pub, angles)):
            msg = JointState(name=self.names, position=list(values))
            msg.header.stamp = stamp
            msg.header.frame_id = self.settings.frame_id
            pub.publish(msg)

    # -- state --------------------------------------------------------------------------------------------

    def on_event(self, kind: str, text: str) -> None:
        if kind == "session":
            self.health.connected, self.health.session, self.health.link_text = True, text, "connected"
            self.names = list(self.client.info.get("sensors", [])) if self.client else self.names
            self.clock.reset()
            rospy.loginfo("cyberglove: %s", text)
        elif kind == "status":
            if not self.on_condition(self.client.condition, text):
                return  # a sample error or no change: the periodic diagnostics carry it
        elif kind == "lost":
            if self.health.connected or self.health.link_text != text:
                rospy.logwarn("cyberglove: server lost or unreachable: %s (retrying)", text)
            self.health.connected, self.health.link_text = False, text
        elif kind == "finished":
            rospy.loginfo("cyberglove: %s; shutting down", text)
            rospy.signal_shutdown(text)
        else:
            rospy.loginfo("cyberglove: %s", text)
        self.publish_diagnostics()

    def on_condition(self, condition: int, text: str) -> bool:
        """Whether the glove's condition changed (a sample error is none)."""
        changed, line = self.health.condition_changed(condition, text, rospy.get_time())
        if self.feed is not None and changed:
            self.health.connected = condition != NO_GLOVE
            self.health.link_text = CONDITION_NAMES.get(condition, "?")
        if line is not None:
            (rospy.loginfo if condition == GLOVE_OK else rospy.logwarn)("cyberglove: %s", line)
        return changed

    def publish_diagnostics(self) -> None:
        source = self.client or self.feed
        self.health.counts = dict(source.stats if self.client else source.counts)
        self.health.clock_offset = self.clock.offset
        statuses = self.health.statuses(rospy.get_time())
        with contextlib.suppress(rospy.ROSException):
            self.diag_pub.publish(to_diagnostic_array(statuses, rospy.Time.now()))

    def shutdown(self) -> None:
        rospy.loginfo("cyberglove: stopping")
        (self.client or self.feed).stop()


def main() -> None:
    run_node("cyberglove", CybergloveNode, errors=(CalibrationError, ValueError))
