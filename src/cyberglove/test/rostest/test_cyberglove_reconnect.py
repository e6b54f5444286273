#!/usr/bin/env python3
"""The cyberglove node through server loss (clean stop and kill) and return, and glove faults."""

from __future__ import annotations

import signal
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from bento_common.waiting import Inbox, wait_for
from cyberglove.bridge.server_process import ServerProcess
from cyberglove.srv import InjectFault


def glove_status(array):
    for status in array.status:
        if status.name.startswith("cyberglove:"):
            return status
    return None


class CybergloveReconnectTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_cyberglove_reconnect")
        cls.states, cls.diagnostics = Inbox(), Inbox()
        rospy.Subscriber("/cyberglove/calibrated/joint_states", JointState, cls.states, queue_size=500)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.diagnostics, queue_size=500)
        cls.server = ServerProcess(rospy.get_param("~link"), rospy.get_param("~calibration"),
                                   rospy.get_param("~port_file"))

    @classmethod
    def tearDownClass(cls) -> None:
        cls.stop_server(signal.SIGTERM)

    @classmethod
    def start_server(cls) -> None:
        cls.server.start()

    @classmethod
    def stop_server(cls, how: int) -> None:
        cls.server.stop(how)

    def wait_streaming(self, what: str) -> None:
        mark = self.states.mark()
        self.states.wait_count(10, what, since=mark, timeout=60)

    def wait_level(self, level: int, what: str, contains: str = "", mark: int | None = None) -> str:
        """The message of the first glove status at ``level`` after ``mark`` (default: from now)."""
        mark = self.diagnostics.mark() if mark is None else mark

        def found(arrays):
            for array in arrays:
                status = glove_status(array)
                if status is not None and status.level == level and contains in status.message:
                    return status.message
            return None

        try:
            return self.diagnostics.wait_for(found, what, since=mark, timeout=60)
        except AssertionError as error:
            statuses = [glove_status(a) for a in self.diagnostics.items(mark)]
            seen = [(s.level, s.message) for s in statuses if s is not None]
            raise AssertionError(f"{error}; glove statuses seen: {sorted(set(seen))}") from None

    def test_server_loss_and_return_and_glove_faults(self) -> None:
        self.start_server()
        self.wait_streaming("joint states from the first server")
        self.wait_level(0, "OK diagnostics while streaming")

        mark = self.diagnostics.mark()
        self.stop_server(signal.SIGTERM)  # a clean stop: the stream ends with an end record
        self.wait_level(2, "ERROR diagnostics without the server", mark=mark)
        self.start_server()
        self.wait_streaming("joint states after the server returned")

        mark = self.diagnostics.mark()
        self.stop_server(signal.SIGKILL)  # a crash: no end record, the connection just drops
        self.wait_level(2, "ERROR diagnostics after the server was killed", mark=mark)
        self.start_server()
        self.wait_streaming("joint states after the killed server returned")

        rospy.wait_for_service("/glove_sim/inject_fault", 30)
        inject = rospy.ServiceProxy("/glove_sim/inject_fault", InjectFault)
        mark = self.diagnostics.mark()
        self.assertTrue(inject("unplugged", 1).success)
        self.wait_level(2, "ERROR diagnostics for the unplugged glove", "unplugged", mark)
        self.assertTrue(inject("none", 1).success)
        self.wait_streaming("joint states after the glove was plugged in again")
        mark = self.diagnostics.mark()
        self.assertTrue(inject("sample_error", 3).success)
        message = self.wait_level(1, "WARN diagnostics for sample errors", "sample errors", mark)
        self.assertIn("sample errors", message)
        wait_for(lambda: self.server.process.poll() is None, "the server still running")

        stamps = [m.header.stamp.to_sec() for m in self.states.items()]
        self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])), "stamps increase across sessions")


if __name__ == "__main__":
    rostest.rosrun("cyberglove", "cyberglove_reconnect", CybergloveReconnectTest)
