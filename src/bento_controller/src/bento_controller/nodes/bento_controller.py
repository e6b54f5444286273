"""bento_controller: the Bento Arm driver (Dynamixel MX servos on one bus).

Publishes   /bento/joint_states (sensor_msgs/JointState: rad, rad/s, effort = signed load fraction)
            and /bento/motor_states (bento_controller/MotorStateArray) at bus.publish_rate,
            /diagnostics (per servo and for the bus) at bus.diagnostics_rate
Subscribes  /bento/joint_command (bento_controller/JointCommand)
Services    ~torque_enable (std_srvs/SetBool): on = goal at the present position, slow, then torque
            ~hold (std_srvs/Trigger): every joint holds its present position
            ~reload_config (std_srvs/Trigger): read the configuration again (the whole of
            ~config_file when it is set, else ~bus and ~joints) and run it, or keep the old one
Parameters  ~config_file (the arm YAML; the launch file sets it), or ~bus and ~joints (the arm
            configuration, `rosparam load`ed), ~port (overrides bus.port when not empty),
            ~shutdown (overrides bus.shutdown when not empty), ~loop_rate [Hz] (overrides bus.loop_rate
            when not empty; bento_arm.launch sets it with sim:=true), ~connect_timeout [s] (wait for the port)
Exit status 2 for a bad configuration, 3 when the arm is not there as configured (bento_common.errors).
"""

from __future__ import annotations

import contextlib
import logging
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, SetBoolResponse, Trigger, TriggerResponse

from bento_common.diagnostics import to_diagnostic_array
from bento_common.nodes.run import run_node
from bento_common.validation import ConfigError
from bento_controller.config import ArmConfig, node_arm_config
from bento_controller.driver.arm_driver import ArmDriver
from bento_controller.driver.bus_state import BusSnapshot
from bento_controller.driver.commands import CommandRejectedError
from bento_controller.driver.diagnostics import driver_statuses
from bento_controller.msg import JointCommand, MotorState, MotorStateArray


class RospyLogHandler(logging.Handler):
    """Sends the core's Python log records to rosout."""

    LEVELS = ((logging.ERROR, rospy.logerr), (logging.WARNING, rospy.logwarn), (logging.INFO, rospy.loginfo))

    def emit(self, record: logging.LogRecord) -> None:
        for level, log in self.LEVELS:
            if record.levelno >= level:
                log("bento_controller: %s", record.getMessage())
                return
        rospy.logdebug("bento_controller: %s", record.getMessage())


def read_arm_config() -> ArmConfig:
    """The configuration as it stands now on the parameter server (see ``node_arm_config``)."""
    params = None
    if rospy.has_param("~bus") and rospy.has_param("~joints"):
        params = {"bus": rospy.get_param("~bus"), "joints": rospy.get_param("~joints")}
    return node_arm_config(str(rospy.get_param("~config_file", "") or ""), params,
                           port=str(rospy.get_param("~port", "") or ""),
                           shutdown=str(rospy.get_param("~shutdown", "") or ""),
                           namespace=rospy.resolve_name("~"), loop_rate=rospy.get_param("~loop_rate", ""))


class BentoControllerNode:
    def __init__(self) -> None:
        arm = read_arm_config()
        self.joint_pub = rospy.Publisher("/bento/joint_states", JointState, queue_size=10)
        self.motor_pub = rospy.Publisher("/bento/motor_states", MotorStateArray, queue_size=10)
        self.diagnostics_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=5)
        connect_timeout = float(rospy.get_param("~connect_timeout", 10.0))
        self.driver = ArmDriver(arm, connect_timeout, on_publish=self.publish)
        # From here on the bus runs: a SIGINT at any later point must apply the shutdown behaviour, so the
        # hook is in place before anything (a command subscriber, a service) can move the arm.
        rospy.on_shutdown(self.on_shutdown)
        self.command_sub = rospy.Subscriber("/bento/joint_command", JointCommand, self.on_command,
                                            queue_size=10, tcp_nodelay=True)
        self.services = [
            rospy.Service("~torque_enable", SetBool, self.on_torque_enable),
            rospy.Service("~hold", Trigger, self.on_hold),
            rospy.Service("~reload_config", Trigger, self.on_reload),
        ]
        self.diagnostics_timer = rospy.Timer(rospy.Duration(1.0 / arm.bus.diagnostics_rate),
                                             self.on_diagnostics)

    # -- topics --------------------------------------------------------------------------------
    def on_command(self, msg: JointCommand) -> None:
        try:
            latched = self.driver.bus.submit(msg.name, bytearray(msg.mode), msg.position, msg.velocity)
        except CommandRejectedError as exc:
            rospy.logwarn_throttle(1.0, f"bento_controller: rejected /bento/joint_command: {exc}")
            return
        if latched:
            rospy.logwarn_throttle(1.0, "bento_controller: alarm: not commanding " + ", ".join(latched))

    def publish(self, snap: BusSnapshot) -> None:
        """Called from the bus thread every publish period, right after the state read."""
        # The read time on the ROS clock (which is simulated time when /use_sim_time is set).
        stamp = rospy.Time.now() - rospy.Duration.from_sec(max(0.0, time.time() - snap.stamp))
        joints = JointState()
        joints.header.stamp = stamp
        motors = MotorStateArray()
        motors.header.stamp = stamp
        for servo in snap.servos:
            joints.name.append(servo.name)
            joints.position.append(servo.angle)
            joints.velocity.append(servo.velocity)
            joints.effort.append(servo.load)
            motors.motors.append(MotorState(
                name=servo.name, id=servo.id, model_number=servo.model_number,
                goal_position=-1 if servo.goal_position is None else servo.goal_position,
                position=-1 if servo.position is None else servo.position, speed=servo.speed,
                load=servo.load, voltage=servo.voltage, temperature=servo.temperature, error=servo.error,
                torque_limit=servo.torque_limit, torque_enabled=servo.torque_enabled, moving=servo.moving,
                alarm=servo.alarm, stale=servo.stale, comm_errors=servo.comm_errors))
        try:
            self.joint_pub.publish(joints)
            self.motor_pub.publish(motors)
        except rospy.ROSException:
            pass  # shutting down

    def on_diagnostics(self, _event) -> None:
        statuses = driver_statuses(self.driver.bus.snapshot(), self.driver.arm)
        # the timer can fire once more after shutdown has closed the topic
        with contextlib.suppress(rospy.ROSException):
            self.diagnostics_pub.publish(to_diagnostic_array(statuses, rospy.Time.now()))

    # -- services ------------------------------------------------------------------------------
    def on_torque_enable(self, request) -> SetBoolResponse:
        ok, message = self.driver.bus.torque_enable(bool(request.data))
        (rospy.loginfo if ok else rospy.logwarn)("bento_controller: torque %s: %s",
                                                 "on" if request.data else "off", message)
        return SetBoolResponse(success=ok, message=message)

    def on_hold(self, _request) -> TriggerResponse:
        ok, message = self.driver.bus.hold()
        return TriggerResponse(success=ok, message=message)

    def on_reload(self, _request) -> TriggerResponse:
        try:
            arm = read_arm_config()
        except ConfigError as exc:
            rospy.logerr("bento_controller: reload refused: %s", exc)
            return TriggerResponse(success=False, message=str(exc))
        ok, message = self.driver.reload(arm)
        (rospy.loginfo if ok else rospy.logerr)("bento_controller: reload_config: %s", message)
        return TriggerResponse(success=ok, message=message)

    def on_shutdown(self) -> None:
        self.driver.stop()  # logs the shutdown behaviour it applied


def start() -> BentoControllerNode:
    """The core's log to rosout, then the node."""
    core_log = logging.getLogger("bento_controller")
    core_log.addHandler(RospyLogHandler())
    core_log.setLevel(logging.INFO)
    core_log.propagate = False
    return BentoControllerNode()


def main() -> None:
    run_node("bento_controller", start)
