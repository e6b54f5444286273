"""message_relay: republish every message of type ~type from ~input on ~output unchanged.

The stack's rostests use it to prove that a message of the contract survives a real ROS transport
(serialization, connection header, md5 check) between two nodes.
"""

from __future__ import annotations

import roslib.message
import rospy

from bento_common.nodes.run import run_node
from bento_common.validation import ConfigError


class MessageRelay:
    def __init__(self) -> None:
        type_name = rospy.get_param("~type")
        message_class = roslib.message.get_message_class(type_name)
        if message_class is None:
            raise ConfigError([f"~type: unknown message type {type_name!r} (is the workspace built?)"],
                              rospy.get_name(), "message_relay parameters")
        publisher = rospy.Publisher("~output", message_class, queue_size=100, latch=True)
        rospy.Subscriber("~input", message_class, publisher.publish, queue_size=100)
        rospy.loginfo("message_relay: %s %s -> %s", type_name, rospy.resolve_name("~input"),
                      rospy.resolve_name("~output"))


def main() -> None:
    run_node("message_relay", MessageRelay)
