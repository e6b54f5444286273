"""dynamixel_sim: the Bento Arm's Dynamixel servo bus, emulated on a pseudo-terminal.

Parameters  ~bus, ~joints   the arm configuration (the launch file rosparam-loads the YAML here), or
            ~config         a path to the arm configuration YAML (used when ~joints is not set)
            ~link           symlink to the pty [default: $ROS_HOME/ttyBENTO_SIM; "" = no link]
            ~protocol       override the configuration's protocol (1.0 or 2.0)
            ~return_delay_us  Return Delay Time of every servo [us] (default: factory 500 us)
            ~wire_time      hold replies for the modelled bus time [default: true]
            ~faults         fault specs applied at start-up, e.g. ["missing:3", "alarm:2:overload"]
            ~shutdown_grace at shutdown, keep serving until the client has been silent for
                            ~shutdown_quiet [s] (default 0.5), at most this long [s] (default 5.0)
Publishes   ~port (std_msgs/String, latched): the pty path ("" while the port has vanished);
            /diagnostics at 1 Hz (packets, replies, injected faults)
Sets        ~port_path: the pty path
Services    ~inject_fault (bento_controller/InjectFault)
Exit status 2 for a bad configuration or fault spec, 3 when the pty or its link cannot be made
(bento_common.errors).
"""

from __future__ import annotations

import os

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import String

from bento_common.diagnostics import to_diagnostic_array
from bento_common.nodes.run import run_node
from bento_common.validation import ConfigError
from bento_controller.emulator.dynamixel_sim import DynamixelSim
from bento_controller.emulator.faults import parse_fault
from bento_controller.emulator.sim_status import sim_status
from bento_controller.srv import InjectFault, InjectFaultResponse


def default_link() -> str:
    ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return os.path.join(ros_home, "ttyBENTO_SIM")


def arm_config_source():
    if rospy.has_param("~joints"):
        return {"bus": rospy.get_param("~bus", {}), "joints": rospy.get_param("~joints")}
    if rospy.has_param("~config"):
        return rospy.get_param("~config")
    raise ConfigError(["set ~bus and ~joints (rosparam load the arm YAML) or ~config (its path)"])


class DynamixelSimNode:
    def __init__(self) -> None:
        link = rospy.get_param("~link", default_link()) or None
        protocol = rospy.get_param("~protocol", None)
        delay = rospy.get_param("~return_delay_us", None)
        self.sim = DynamixelSim.from_arm_config(
            arm_config_source(),
            link=link,
            protocol=protocol,
            return_delay_us=None if delay is None else int(delay),
            wire_time=bool(rospy.get_param("~wire_time", True)),
        )
        self.port_pub = rospy.Publisher("~port", String, queue_size=1, latch=True)
        self.diagnostics_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        self.sim.on_port_change(self.on_port_change)
        self.faults_applied = []
        port = self.sim.start()
        servos = ", ".join(f"{s.id}:{s.model}" for s in self.sim.bus.servos)
        rospy.loginfo(
            "dynamixel_sim: Protocol %.1f at %d bps on %s, servos %s",
            self.sim.bus.protocol,
            self.sim.bus.baud,
            port,
            servos,
        )
        for spec in rospy.get_param("~faults", []):
            self.faults_applied.append(self.sim.inject(**parse_fault(str(spec))))
            rospy.logwarn("dynamixel_sim: %s", self.faults_applied[-1])
        self.service = rospy.Service("~inject_fault", InjectFault, self.on_inject)
        self.timer = rospy.Timer(rospy.Duration(1.0), self.publish_diagnostics)
        self.shutdown_quiet = float(rospy.get_param("~shutdown_quiet", 0.5))
        self.shutdown_grace = float(rospy.get_param("~shutdown_grace", 5.0))
        rospy.on_shutdown(self.shutdown)

    def on_port_change(self, slave_path: str) -> None:
        rospy.set_param("~port_path", slave_path)
        self.port_pub.publish(String(data=slave_path))

    def on_inject(self, req):
        try:
            message = self.sim.inject(req.fault, req.servo_id, req.alarm, req.count, req.value)
        except (ValueError, KeyError) as exc:
            reason = exc.args[0] if exc.args else repr(exc)
            rospy.logwarn("dynamixel_sim: fault refused: %s", reason)
            return InjectFaultResponse(success=False, message=str(reason))
        rospy.logwarn("dynamixel_sim: %s", message)
        self.faults_applied.append(message)
        return InjectFaultResponse(success=True, message=message)

    def publish_diagnostics(self, _event) -> None:
        status = sim_status(self.sim.snapshot(), self.sim.link or "pty")
        self.diagnostics_pub.publish(to_diagnostic_array([status], rospy.Time.now()))

    def shutdown(self) -> None:
        # roslaunch stops the driver at the same moment: let its shutdown behaviour reach the servos.
        quiet = self.sim.wait_until_quiet(self.shutdown_quiet, self.shutdown_grace)
        rospy.loginfo("dynamixel_sim: stopping after %d packets%s", self.sim.stats["packets"],
                      "" if quiet else f" (the client was still talking after {self.shutdown_grace:.1f} s)")
        self.sim.stop()


def main() -> None:
    run_node("dynamixel_sim", DynamixelSimNode, errors=(ValueError, KeyError), startup_errors=(OSError,))
