"""myo_raw: one Thalmic Myo armband behind a BLED112 dongle, as ROS topics.

Publishes myo_emg (EmgArray, one message per sample, stamped by the sample clock), myo_imu
(sensor_msgs/Imu in SI), myo_arm (MyoArm, latched) and myo_gest (UInt8 pose), and /diagnostics;
subscribes ~vibrate (UInt8 1-3). Topic names are relative, so a namespace per armband separates
several Myos.
"""

from __future__ import annotations

import contextlib

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Imu
from std_msgs.msg import UInt8

from bento_common.diagnostics import to_diagnostic_array
from bento_common.nodes.run import run_node
from myo_ros.client import myohw
from myo_ros.client.dongle import DongleError, find_bled112
from myo_ros.client.session import MyoSession
from myo_ros.config import raw_node_settings
from myo_ros.msg import EmgArray, MyoArm


class MyoRawNode:
    def __init__(self) -> None:
        self.config, self.options = raw_node_settings(rospy.get_param("~", {}), rospy.get_name())
        o = self.options
        self.emg_pub = rospy.Publisher(o.emg_topic, EmgArray, queue_size=o.queue_size)
        self.imu_pub = rospy.Publisher(o.imu_topic, Imu, queue_size=o.queue_size)
        self.arm_pub = rospy.Publisher(o.arm_topic, MyoArm, queue_size=1, latch=True)
        self.gest_pub = rospy.Publisher(o.gest_topic, UInt8, queue_size=10)
        self.diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=10)
        self.name = f"myo_raw: {rospy.get_namespace().strip('/') or 'Myo'} armband"
        self.session = MyoSession(self.config, self, self.port)
        rospy.Subscriber(o.vibrate_topic, UInt8, self.on_vibrate, queue_size=5)
        rospy.Timer(rospy.Duration(o.diagnostics_period), lambda _: self.publish_diagnostics())
        rospy.on_shutdown(self.shutdown)
        self.session.start()

    def port(self) -> str:
        if self.options.port_param:
            port = str(rospy.get_param(self.options.port_param, ""))
            if not port:
                raise DongleError(f"no device in the parameter {self.options.port_param} (yet)")
            return port
        return self.config.port or find_bled112()

    # --- the session's sink (its reader thread) ----------------------------------------------------

    def emg(self, first_index: int, samples: list, stamps: list, moving: int) -> None:
        for pods, stamp in zip(samples, stamps):
            msg = EmgArray(data=list(pods), moving=moving)
            msg.header.stamp = rospy.Time.from_sec(stamp)
            msg.header.frame_id = self.options.frame_id
            self.emg_pub.publish(msg)

    def imu(self, index: int, sample: myohw.ImuSample, stamp: float) -> None:
        msg = Imu()
        msg.header.stamp = rospy.Time.from_sec(stamp)
        msg.header.frame_id = self.options.frame_id
        o, a, g = msg.orientation, msg.linear_acceleration, msg.angular_velocity
        o.x, o.y, o.z, o.w = sample.orientation
        a.x, a.y, a.z = sample.linear_acceleration
        g.x, g.y, g.z = sample.angular_velocity
        # All-zero covariances: "unknown", as sensor_msgs/Imu defines it (the Myo reports none).
        self.imu_pub.publish(msg)

    def classifier(self, event: myohw.ClassifierEvent, stamp: float) -> None:
        if event.kind in (myohw.ARM_SYNCED, myohw.ARM_UNSYNCED):
            msg = MyoArm(arm=event.arm, xdir=event.xdir)
            msg.header.stamp = rospy.Time.from_sec(stamp)
            msg.header.frame_id = self.options.frame_id
            self.arm_pub.publish(msg)
        elif event.kind == myohw.POSE:
            self.gest_pub.publish(UInt8(data=event.pose))

    def state(self, state: str, detail: str) -> None:
        text = f"{self.name}: {state}" + (f" ({detail})" if detail else "")
        if state == "error":
            rospy.logerr(text)
        elif state == "disconnected":
            rospy.logwarn(text)
        else:
            rospy.loginfo(text)
        self.publish_diagnostics()

    # --- ROS side ------------------------------------------------------------------------------

    def on_vibrate(self, msg: UInt8) -> None:
        try:
            self.session.vibrate(msg.data)
        except (DongleError, ValueError) as error:
            rospy.logwarn("%s: vibrate %d: %s", self.name, msg.data, error)

    def publish_diagnostics(self) -> None:
        with contextlib.suppress(rospy.ROSException):
            self.diag_pub.publish(to_diagnostic_array(self.session.statuses(self.name), rospy.Time.now()))

    def shutdown(self) -> None:
        rospy.loginfo("%s: disconnecting the armband and closing the port", self.name)
        self.session.stop()


def main() -> None:
    run_node("myo_raw", MyoRawNode)
