"""myo_sim: an emulated BLED112 dongle with a Myo armband, on a pseudo-terminal.

The device path is the parameter ~device once it is up (give it to myo_raw as ~port, or name the
parameter in myo_raw's ~port_param). ~inject_fault (InjectFault) drops the link, silences the
dongle, sends garbage or a classifier event. ~session_start, ~session_first_emg and
~session_first_imu say when the current connection's first samples were taken, for benchmarks;
~vibrations lists the vibration commands the armband received. ~activation (myo_ros/Activation) holds
the 8 pods' muscle activity while it streams (a virtual subject at 25-100 Hz; synthetic signal only).
"""

from __future__ import annotations

import rospy

from bento_common.nodes.run import run_node
from bento_common.validation import ConfigError
from myo_ros.config import sim_settings
from myo_ros.emulator.dongle_sim import DongleSim
from myo_ros.emulator.live_input import LiveActivation
from myo_ros.emulator.myo_model import MyoModel
from myo_ros.emulator.signals import make_source
from myo_ros.msg import Activation
from myo_ros.srv import InjectFault, InjectFaultResponse


class MyoSimNode:
    def __init__(self) -> None:
        p = sim_settings(rospy.get_param("~", {}), rospy.get_name())
        model = MyoModel(name=p.get("name", "Myo"), firmware=tuple(p.get("firmware", (1, 5, 1970, 2))),
                         battery=p.get("battery", 87))
        try:
            source = make_source(p.get("signal", "synthetic"), p.get("signal_file", ""))
        except ValueError as error:
            raise ConfigError([str(error)], rospy.get_name(), "myo_sim parameters") from None
        self.sim = DongleSim(
            source, address=p.get("address", "FA:3A:9A:16:C4:12"), model=model, rssi=p.get("rssi", -57),
            classifier_bytes=p.get("classifier_bytes", 6), pose_period=p.get("pose_period", 2.0),
            battery_period=p.get("battery_period", 5.0), sync_delay=p.get("sync_delay", 0.5),
            other_devices=p.get("other_devices", 1),
        )
        self._published_start = None
        self._published_vibrations: list = []
        rospy.Service("~inject_fault", InjectFault, self.on_fault)
        rospy.Timer(rospy.Duration(0.2), lambda _: self.publish_session())
        self.live = LiveActivation(source, p.get("stale_timeout", 0.5))
        rospy.Subscriber("~activation", Activation, self.on_activation, queue_size=10, tcp_nodelay=True)
        rospy.Timer(rospy.Duration(self.live.timeout / 4.0), self.on_expire)
        rospy.on_shutdown(self.shutdown)
        self.sim.start()
        rospy.set_param("~device", self.sim.device)
        rospy.loginfo("myo_sim: BLED112 with Myo %s (firmware %s) on %s",
                      p.get("address", "FA:3A:9A:16:C4:12"), ".".join(str(v) for v in model.firmware),
                      self.sim.device)

    def on_fault(self, req) -> InjectFaultResponse:
        try:
            message = self.sim.inject(req.fault, req.value)
        except ValueError as error:
            return InjectFaultResponse(success=False, message=str(error))
        rospy.logwarn("myo_sim: fault %s: %s", req.fault, message)
        return InjectFaultResponse(success=True, message=message)

    def on_activation(self, msg: Activation) -> None:
        problem = self.live.apply(msg.levels, rospy.get_time())
        if problem:
            rospy.logwarn_throttle(5.0, f"myo_sim: ~activation refused: {problem}")

    def on_expire(self, _event) -> None:
        if self.live.expire(rospy.get_time()):
            rospy.loginfo("myo_sim: ~activation silent: back to the synthetic bursts")

    def publish_session(self) -> None:
        vibrations = list(self.sim.model.vibrations)
        if vibrations != self._published_vibrations:
            rospy.set_param("~vibrations", vibrations)
            self._published_vibrations = vibrations
        start = self.sim.session_start
        if start is not None and start != self._published_start:
            rospy.set_param("~session_first_emg", self.sim.session_first_emg)
            rospy.set_param("~session_first_imu", self.sim.session_first_imu)
            rospy.set_param("~session_start", start)
            self._published_start = start

    def shutdown(self) -> None:
        self.sim.stop()


def main() -> None:
    run_node("myo_sim", MyoSimNode, startup_errors=(OSError,))
