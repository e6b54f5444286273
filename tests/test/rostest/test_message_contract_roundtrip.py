#!/usr/bin/env python3
"""Every message of the contract crosses a real ROS transport through a relay node unchanged."""

from __future__ import annotations

import unittest

import rospy
import rostest
from bento_lfd_tests.contract import RELAY_NODES, messages_equal, sample_messages

from bento_common.waiting import Inbox, wait_for


class MessageContractRoundTrip(unittest.TestCase):
    def test_every_contract_message_round_trips(self) -> None:
        for type_name, message in sample_messages().items():
            with self.subTest(type=type_name):
                received = self._send_through_relay(RELAY_NODES[type_name], message)
                self.assertIsNotNone(received, f"no {type_name} came back from the relay")
                self.assertTrue(messages_equal(message, received), f"{type_name} changed in transit")

    def test_relay_preserves_message_type_identity(self) -> None:
        # A subscriber with the wrong md5 never connects: the relay must republish the exact type.
        topic_types = dict(rospy.get_published_topics())
        for type_name, node in RELAY_NODES.items():
            with self.subTest(type=type_name):
                self.assertEqual(topic_types.get(f"/{node}/output"), type_name)

    @staticmethod
    def _send_through_relay(node: str, message: object, timeout: float = 20.0) -> object:
        received = Inbox()
        subscriber = rospy.Subscriber(f"/{node}/output", type(message), received)
        publisher = rospy.Publisher(f"/{node}/input", type(message), queue_size=1, latch=True)
        try:
            wait_for(lambda: publisher.get_num_connections() > 0, f"the relay {node} subscribed", timeout)
            publisher.publish(message)
            return received.wait_count(1, f"the message back from {node}", timeout)[0]
        finally:
            subscriber.unregister()
            publisher.unregister()


if __name__ == "__main__":
    rospy.init_node("test_message_contract_roundtrip")
    rostest.rosrun("bento_lfd_tests", "message_contract", MessageContractRoundTrip)
