"""trigno_sim: an emulated Trigno base station (TCU SDK server) with run-time signal control and faults.

Services: ~set_activation (SetActivation), ~set_roll (SetRoll), ~inject_fault (InjectFault).
Subscribes: ~activation (Activation), ~roll (Roll): the same control streamed, e.g. by a virtual subject
at 25-100 Hz; a stream silent for ~stale_timeout is released.
The ports it listens on are in the parameter ~bound_ports once it is up.
"""

from __future__ import annotations

import rospy

from bento_common.nodes.run import run_node
from delsys_trigno.emulator import control, faults
from delsys_trigno.emulator.settings import settings_from_params, sim_from_settings
from delsys_trigno.msg import Activation, Roll
from delsys_trigno.srv import (
    InjectFault,
    InjectFaultResponse,
    SetActivation,
    SetActivationResponse,
    SetRoll,
    SetRollResponse,
)


class TrignoSimNode:
    def __init__(self) -> None:
        settings = settings_from_params(rospy.get_param("~", {}), rospy.get_name())
        self.sim = sim_from_settings(settings)
        # The emulator's sample clock, for checking stamps: sample k of a session is at start + k / rate.
        self.sim.on_start = lambda start: rospy.set_param("~session_start", start)
        self.sim.start()
        bound = {f"{name}_port": port for name, port in self.sim.ports.items()}
        rospy.set_param("~bound_ports", bound)
        rospy.loginfo("trigno_sim: listening on %s (%s)", self.sim.host, bound)
        rospy.Service("~set_activation", SetActivation, self.on_set_activation)
        rospy.Service("~set_roll", SetRoll, self.on_set_roll)
        rospy.Service("~inject_fault", InjectFault, self.on_inject_fault)
        self.live = control.LiveInput(self.sim, settings["stale_timeout"])
        rospy.Subscriber("~activation", Activation, self.on_activation, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("~roll", Roll, self.on_roll, queue_size=10, tcp_nodelay=True)
        rospy.Timer(rospy.Duration(self.live.timeout / 4.0), self.on_expire)
        rospy.on_shutdown(self.sim.stop)

    def on_activation(self, msg: Activation) -> None:
        problem = self.live.activation(list(bytearray(msg.sensors)), msg.levels, rospy.get_time())
        if problem:
            rospy.logwarn_throttle(5.0, f"trigno_sim: ~activation refused: {problem}")

    def on_roll(self, msg: Roll) -> None:
        problem = self.live.roll(list(bytearray(msg.sensors)), msg.rolls, rospy.get_time())
        if problem:
            rospy.logwarn_throttle(5.0, f"trigno_sim: ~roll refused: {problem}")

    def on_expire(self, _event) -> None:
        for what in self.live.expire(rospy.get_time()):
            rospy.loginfo("trigno_sim: live input silent: %s released", what)

    def on_set_activation(self, req) -> SetActivationResponse:
        return SetActivationResponse(*control.set_activation(self.sim, req.sensors, req.levels))

    def on_set_roll(self, req) -> SetRollResponse:
        return SetRollResponse(*control.set_roll(self.sim, req.sensor, req.roll, req.release))

    def on_inject_fault(self, req) -> InjectFaultResponse:
        request = faults.FaultRequest(req.fault, req.stream or "emg", req.duration, req.size, req.reply,
                                      tuple(req.sensors), req.value)
        success, message = faults.inject(self.sim, request)
        if success:
            rospy.logwarn("trigno_sim: %s", message)
        return InjectFaultResponse(success, message)


def main() -> None:
    run_node("trigno_sim", TrignoSimNode, startup_errors=(OSError,))
