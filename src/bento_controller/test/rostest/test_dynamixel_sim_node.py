#!/usr/bin/env python3
"""dynamixel_sim as a node: its latched ~port, the ~inject_fault service and /diagnostics."""

from __future__ import annotations

import os
import unittest

import dynamixel_sdk as dxl
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rostest_support import TIMEOUT, wait_for
from std_msgs.msg import String

from bento_controller.srv import InjectFault

NODE = "/dynamixel_sim"
# The SDK waits 2 x LATENCY_TIMER + 2 ms for a reply (34 ms). A loaded CI machine can deschedule the
# emulator for longer, so replies get 2 s here, except the one this test expects to time out.
SDK_LATENCY_TIMER = dxl.port_handler.LATENCY_TIMER
dxl.port_handler.LATENCY_TIMER = 1000


class DynamixelSimNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_dynamixel_sim_node")
        cls.ports: list[str] = []
        cls.diagnostics: list[DiagnosticArray] = []
        rospy.Subscriber(NODE + "/port", String, lambda m: cls.ports.append(m.data))
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.diagnostics.append)
        rospy.wait_for_service(NODE + "/inject_fault", timeout=TIMEOUT)
        cls.inject = rospy.ServiceProxy(NODE + "/inject_fault", InjectFault)
        assert wait_for(lambda: cls.ports and cls.ports[-1], "cls.ports and cls.ports[-1]")
        cls.link = rospy.get_param(NODE + "/link")

    def open(self):
        port = dxl.PortHandler(self.link)
        self.assertTrue(port.openPort())
        self.addCleanup(port.closePort)
        return port, dxl.PacketHandler(1.0)

    def test_1_port_is_published_and_linked(self) -> None:
        self.assertEqual(os.path.realpath(self.link), self.ports[-1])
        self.assertEqual(rospy.get_param(NODE + "/port_path"), self.ports[-1])
        port, ph = self.open()
        for servo_id, model in {1: 310, 2: 320, 3: 29, 4: 29, 5: 29}.items():
            self.assertEqual(ph.ping(port, servo_id), (model, dxl.COMM_SUCCESS, 0))
        # The start-up fault from ~faults is in effect and reported.
        self.assertTrue(
            wait_for(
                lambda: any(
                    s.name.startswith("dynamixel_sim") and s.level == DiagnosticStatus.WARN
                    for d in self.diagnostics
                    for s in d.status
                ), "any( s.name.startswith('dynamixel_sim') and s.level == DiagnosticSt..."
            )
        )

    def test_2_faults_through_the_service(self) -> None:
        port, ph = self.open()
        reply = self.inject(fault="missing", servo_id=4)
        self.assertTrue(reply.success, reply.message)
        dxl.port_handler.LATENCY_TIMER = SDK_LATENCY_TIMER
        try:
            self.assertEqual(ph.ping(port, 4)[1], dxl.COMM_RX_TIMEOUT)
        finally:
            dxl.port_handler.LATENCY_TIMER = 1000
        port.ser.reset_input_buffer()
        reply = self.inject(fault="alarm", servo_id=2, alarm="overheat")
        self.assertTrue(reply.success, reply.message)
        _, comm, error = ph.read1ByteTxRx(port, 2, 43)
        self.assertEqual(comm, dxl.COMM_SUCCESS)
        self.assertTrue(error & 0x04)
        refused = self.inject(fault="alarm", servo_id=2, alarm="boredom")
        self.assertFalse(refused.success)
        self.assertIn("alarm must be one of", refused.message)
        self.assertFalse(self.inject(fault="missing", servo_id=42).success)
        self.assertTrue(self.inject(fault="clear").success)
        self.assertEqual(ph.ping(port, 4)[1], dxl.COMM_SUCCESS)
        self.assertEqual(ph.read1ByteTxRx(port, 2, 43)[1:], (dxl.COMM_SUCCESS, 0))

    def test_3_port_vanishes_and_comes_back(self) -> None:
        before = len(self.ports)
        reply = self.inject(fault="vanish", value=1.0)
        self.assertTrue(reply.success, reply.message)
        self.assertTrue(wait_for(lambda: "" in self.ports[before:], "'' in self.ports[before:]"))
        self.assertTrue(wait_for(lambda: self.ports[-1] != "" and os.path.exists(self.link),
                                 "self.ports[-1] != '' and os.path.exists(self.link)"))
        port, ph = self.open()
        self.assertEqual(ph.ping(port, 1)[:2], (310, dxl.COMM_SUCCESS))


if __name__ == "__main__":
    rostest.rosrun("bento_controller", "dynamixel_sim_node", DynamixelSimNodeTest)
