#!/usr/bin/env python3
"""bento_controller as a node on a real roscore, against the servo-bus emulator through its pty.

The test hosts the emulator itself (so it can inject faults and look at the servos directly) on
the link path the driver was started with; the driver waits for the port to appear.
"""

from __future__ import annotations

import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import unittest

import roslib.packages
import rospy
import rostest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rostest_support import TIMEOUT, Listener, wait_for
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from bento_controller.config import load_arm_config
from bento_controller.control_table import RAD_PER_TICK
from bento_controller.emulator.dynamixel_sim import DynamixelSim
from bento_controller.msg import JointCommand, MotorStateArray
from bento_controller.units import rad_to_ticks

DRIVER = "/bento_controller"


def command(names, modes, positions=(), velocities=()) -> JointCommand:
    msg = JointCommand(name=list(names), mode=list(modes), position=list(positions),
                       velocity=list(velocities))
    msg.header.stamp = rospy.Time.now()
    return msg


class BentoControllerNodeTest(unittest.TestCase):
    sim: DynamixelSim

    @classmethod
    def setUpClass(cls) -> None:
        rospy.init_node("test_bento_controller_node")
        cls.link = rospy.get_param("~link")
        os.makedirs(os.path.dirname(cls.link), exist_ok=True)
        cls.config = rospy.get_param("~config")
        cls.arm = load_arm_config(cls.config)
        cls.sim = DynamixelSim.from_arm_config(cls.config, link=cls.link, return_delay_us=0)
        cls.sim.start()
        cls.joints = Listener("/bento/joint_states", JointState)
        cls.motors = Listener("/bento/motor_states", MotorStateArray)
        cls.diagnostics = Listener("/diagnostics", DiagnosticArray)
        cls.pub = rospy.Publisher("/bento/joint_command", JointCommand, queue_size=10)
        for name in ("torque_enable", "hold"):
            rospy.wait_for_service(f"{DRIVER}/{name}", timeout=TIMEOUT)
        cls.torque = rospy.ServiceProxy(f"{DRIVER}/torque_enable", SetBool)
        cls.hold = rospy.ServiceProxy(f"{DRIVER}/hold", Trigger)
        cls.reload = rospy.ServiceProxy(f"{DRIVER}/reload_config", Trigger)
        assert wait_for(lambda: cls.joints.get() is not None and cls.pub.get_num_connections() > 0,
                        "cls.joints.get() is not None and cls.pub.get_num_connections() > 0")
        assert wait_for(lambda: cls.diagnostics.get() is not None, "cls.diagnostics.get() is not None")

    @classmethod
    def tearDownClass(cls) -> None:
        cls.sim.stop()

    def setUp(self) -> None:
        self.sim.inject("clear")
        self.assertTrue(self.torque(True).success)

    # -- shared steps ----------------------------------------------------------------------------
    def send(self, *args) -> None:
        self.pub.publish(command(*args))

    def angle(self, name: str) -> float:
        msg = self.joints.get()
        return msg.position[msg.name.index(name)]

    def status(self, name: str) -> DiagnosticStatus | None:
        msg = self.diagnostics.get()
        if msg is None:
            return None
        for status in msg.status:
            if status.name == f"bento_controller: {name}":
                return status
        return None

    def hand_message(self) -> str:
        status = self.status("hand")
        return "" if status is None else status.message

    def value(self, name: str, key: str) -> str | None:
        status = self.status(name)
        if status is None:
            return None
        return {kv.key: kv.value for kv in status.values}.get(key)

    # -- the tests -----------------------------------------------------------------------------
    def test_joint_states_at_the_publish_rate(self) -> None:
        # The header stamps are the state-read times on the bus thread: their median interval is the
        # publish period, however late a loaded machine delivers some of the messages.
        start = self.joints.count()
        self.assertTrue(wait_for(lambda: self.joints.count() >= start + 100,
                                 "self.joints.count() >= start + 100"))
        intervals = [b - a for a, b in zip(self.joints.stamps_since(start)[:-1],
                                           self.joints.stamps_since(start)[1:])]
        period = 1.0 / self.arm.bus.publish_rate
        self.assertAlmostEqual(statistics.median(intervals), period, delta=0.25 * period)
        msg = self.joints.get()
        self.assertEqual(list(msg.name), self.arm.names)
        self.assertEqual(len(msg.position), 5)
        self.assertEqual(len(msg.effort), 5)
        motors = self.motors.get()
        self.assertEqual([m.id for m in motors.motors], [1, 2, 3, 4, 5])
        self.assertTrue(all(not m.stale and m.torque_enabled for m in motors.motors))

    def test_position_and_position_velocity_reach_their_targets(self) -> None:
        modes = [JointCommand.POSITION, JointCommand.POSITION_VELOCITY]
        self.send(["elbow_flexion", "wrist_rotation"], modes, [0.4, -0.6], [0.0, 1.5])
        tolerance = self.arm.joint("elbow_flexion").tolerance
        self.assertTrue(wait_for(lambda: abs(self.angle("elbow_flexion") - 0.4) < tolerance
                                 and abs(self.angle("wrist_rotation") + 0.6) < tolerance,
                                 "abs(self.angle('elbow_flexion') - 0.4) < tolerance and abs(self.ang..."))
        elbow = self.sim.bus.servo(2)
        self.assertTrue(wait_for(lambda: abs(elbow.present_position - rad_to_ticks(0.4)) <= 1,
                                 "abs(elbow.present_position - rad_to_ticks(0.4)) <= 1"))
        # Beyond the limit: the joint stops at the limit.
        self.send(["hand"], [JointCommand.POSITION], [3.0])
        self.assertTrue(wait_for(lambda: self.sim.bus.servo(5).present_position == 2800,
                                 "self.sim.bus.servo(5).present_position == 2800"))

    def test_velocity_command_expires_after_the_watchdog(self) -> None:
        self.send(["wrist_flexion"], [JointCommand.POSITION], [0.0])
        self.assertTrue(wait_for(lambda: abs(self.angle("wrist_flexion")) < 0.03,
                                 "abs(self.angle('wrist_flexion')) < 0.03"))
        expiries = int(self.value("bus", "watchdog expiries") or 0)

        def moving() -> bool:  # repeated until the joint moves: a stalled driver may expire one
            self.send(["wrist_flexion"], [JointCommand.VELOCITY], [], [0.5])
            return self.angle("wrist_flexion") > 0.05

        self.assertTrue(wait_for(moving, "moving"))
        # The last command is never repeated: the joint stops on its own, far from its limit
        # (at 0.5 rad/s it would need 3 s to get there).
        self.assertTrue(wait_for(self.settled, "self.settled"))
        stopped = self.angle("wrist_flexion")
        limit = (3328 - 2048) * 2 * math.pi / 4096
        self.assertLess(stopped, limit - 0.5)
        self.assertTrue(wait_for(lambda: int(self.value("bus", "watchdog expiries")) > expiries,
                                 "int(self.value('bus', 'watchdog expiries')) > expiries"))
        self.assertAlmostEqual(self.angle("wrist_flexion"), stopped, delta=0.02)

    def settled(self) -> bool:
        """No joint moves in two consecutive joint_states."""
        before = self.joints.get()
        self.assertTrue(wait_for(lambda: self.joints.get() is not before, "self.joints.get() is not before"))
        after = self.joints.get()
        return all(abs(a - b) < 1e-3 for a, b in zip(before.position, after.position))

    def test_torque_off_and_on(self) -> None:
        response = self.torque(False)
        self.assertTrue(response.success, response.message)
        self.assertTrue(all(not s.torque_enabled for s in self.sim.bus.servos))
        self.assertTrue(wait_for(lambda: not any(m.torque_enabled for m in self.motors.get().motors),
                                 "not any(m.torque_enabled for m in self.motors.get().motors)"))
        self.send(["shoulder_rotation"], [JointCommand.POSITION], [0.7])
        # Evidence that the driver took the command: the joint's mode; then a full cycle later
        # (a later motor_states message) the goal was still not written.
        wait_for(lambda: self.value("shoulder_rotation", "mode") == "POSITION", "the command taken")
        seen = self.motors.count()
        wait_for(lambda: self.motors.count() > seen + 1, "two more motor_states after it")
        self.assertNotEqual(self.sim.bus.servo(1).goal_position, rad_to_ticks(0.7))
        response = self.torque(True)
        self.assertTrue(response.success, response.message)
        servo = self.sim.bus.servo(1)
        self.assertTrue(servo.torque_enabled)
        self.assertEqual(servo.goal_position, servo.present_position)
        self.assertTrue(self.hold().success)

    def test_bad_commands_are_rejected_and_move_nothing(self) -> None:
        self.assertTrue(self.hold().success)
        goals = [s.goal_position for s in self.sim.bus.servos]
        self.assertTrue(wait_for(lambda: self.value("bus", "rejected commands") is not None,
                                 "self.value('bus', 'rejected commands') is not None"))
        before = int(self.value("bus", "rejected commands"))
        self.send(["elbow_flexion", "hand"], [JointCommand.POSITION] * 2, [0.3, float("nan")])
        self.send(["elbow_flexion"], [JointCommand.VELOCITY], [], [float("inf")])
        self.send(["elbow"], [JointCommand.POSITION], [0.3])
        self.send(["elbow_flexion", "hand"], [JointCommand.POSITION] * 2, [0.3])
        self.assertTrue(wait_for(lambda: int(self.value("bus", "rejected commands")) >= before + 4,
                                 "four more rejected commands"))
        # A good command after the bad ones: once it is on the bus, so would they have been.
        self.send(["shoulder_rotation"], [JointCommand.POSITION], [0.1])
        wait_for(lambda: self.sim.bus.servo(1).goal_position == rad_to_ticks(0.1), "the later good command")
        self.assertEqual([s.goal_position for s in self.sim.bus.servos][1:], goals[1:])

    def test_injected_alarm_is_reported_and_stops_the_joint(self) -> None:
        self.send(["elbow_flexion"], [JointCommand.VELOCITY], [], [0.3])
        self.sim.inject("alarm", servo_id=2, alarm="overload")
        self.assertTrue(wait_for(lambda: self.status("elbow_flexion") is not None
                                 and self.status("elbow_flexion").level == DiagnosticStatus.ERROR
                                 and "overload" in self.status("elbow_flexion").message,
                                 "self.status('elbow_flexion') is not None and self.status('elbow_fle..."))
        self.assertTrue(self.motors.get().motors[1].alarm)
        self.assertEqual(self.motors.get().motors[1].torque_limit, 0)
        pinned = self.sim.bus.servo(2).goal_position
        self.send(["elbow_flexion", "hand"], [JointCommand.POSITION] * 2, [0.5, 0.4])
        # The hand's goal, from the same command, shows it was applied; the elbow's did not move.
        wait_for(lambda: self.sim.bus.servo(5).goal_position == rad_to_ticks(0.4), "the hand's part applied")
        self.assertEqual(self.sim.bus.servo(2).goal_position, pinned)
        self.sim.inject("clear_alarm", servo_id=2)
        self.assertTrue(self.torque(True).success)
        self.assertTrue(wait_for(lambda: not self.motors.get().motors[1].alarm,
                                 "not self.motors.get().motors[1].alarm"))
        self.send(["elbow_flexion"], [JointCommand.POSITION], [0.2])
        self.assertTrue(wait_for(lambda: abs(self.angle("elbow_flexion") - 0.2) < 0.03,
                                 "abs(self.angle('elbow_flexion') - 0.2) < 0.03"))

    def test_unplugged_port_then_recovery(self) -> None:
        reconnects = int(self.value("bus", "reconnects"))
        self.sim.inject("vanish")  # gone until the test plugs it back in
        self.assertTrue(wait_for(lambda: self.status("bus").level == DiagnosticStatus.ERROR,
                                 "self.status('bus').level == DiagnosticStatus.ERROR"))
        self.assertTrue(wait_for(lambda: self.value("hand", "stale") == "True",
                                 "self.value('hand', 'stale') == 'True'"))
        self.sim.inject("clear")
        self.assertTrue(wait_for(lambda: self.value("bus", "connected") == "True"
                                 and int(self.value("bus", "reconnects")) > reconnects,
                                 "self.value('bus', 'connected') == 'True' and int(self.value('bus', ..."))
        self.assertTrue(wait_for(lambda: not any(m.stale for m in self.motors.get().motors),
                                 "not any(m.stale for m in self.motors.get().motors)"))
        self.send(["wrist_rotation"], [JointCommand.POSITION], [0.25])
        self.assertTrue(wait_for(lambda: abs(self.angle("wrist_rotation") - 0.25) < 0.03,
                                 "abs(self.angle('wrist_rotation') - 0.25) < 0.03"))

    def test_reload_config(self) -> None:
        original = rospy.get_param(f"{DRIVER}/joints")
        try:
            narrower = [dict(j) for j in original]
            narrower[4]["max"] = 2400
            rospy.set_param(f"{DRIVER}/joints", narrower)
            response = self.reload()
            self.assertTrue(response.success, response.message)
            self.send(["hand"], [JointCommand.POSITION], [3.0])
            self.assertTrue(wait_for(lambda: self.sim.bus.servo(5).goal_position == 2400,
                                     "self.sim.bus.servo(5).goal_position == 2400"))
            broken = [dict(j) for j in original]
            broken[1]["min"] = 3000
            rospy.set_param(f"{DRIVER}/joints", broken)
            response = self.reload()
            self.assertFalse(response.success)
            self.assertIn("joints[1] (elbow_flexion).min: 3000 is not below max 2570", response.message)
            # The narrower limits still apply: away from the limit, then back against it.
            self.send(["hand"], [JointCommand.POSITION], [0.0])
            wait_for(lambda: self.sim.bus.servo(5).goal_position == 2048, "the hand's goal at 0 rad")
            self.send(["hand"], [JointCommand.POSITION], [3.0])
            wait_for(lambda: self.sim.bus.servo(5).goal_position == 2400,
                     "the hand's goal at the narrower limit")
        finally:
            rospy.set_param(f"{DRIVER}/joints", original)
            self.assertTrue(self.reload().success)
        self.send(["hand"], [JointCommand.POSITION], [0.6])
        self.assertTrue(wait_for(lambda: abs(self.angle("hand") - 0.6) < 0.03,
                                 "abs(self.angle('hand') - 0.6) < 0.03"))

    def test_reload_config_replaces_the_whole_configuration(self) -> None:
        """~config_file read whole: a key left out of the new file is back at its default, not kept."""
        with open(self.config) as stream:
            data = yaml.safe_load(stream)
        hot = dict(data, bus=dict(data["bus"], temperature_warn=1.0))  # every servo is warmer than 1 C
        plain = dict(data, bus={k: v for k, v in data["bus"].items() if k != "temperature_warn"})
        with tempfile.TemporaryDirectory() as directory:
            paths = [os.path.join(directory, name) for name in ("hot.yaml", "plain.yaml")]
            for path, content in zip(paths, (hot, plain)):
                with open(path, "w") as stream:
                    yaml.safe_dump(content, stream)
            try:
                rospy.set_param(f"{DRIVER}/config_file", paths[0])
                response = self.reload()
                self.assertTrue(response.success, response.message)
                wait_for(lambda: self.hand_message().startswith("temperature"),
                         "a temperature warning at temperature_warn 1 C")
                rospy.set_param(f"{DRIVER}/config_file", paths[1])
                response = self.reload()
                self.assertTrue(response.success, response.message)
                wait_for(lambda: self.hand_message() == "OK",
                         "no warning once temperature_warn is back at its default")
            finally:
                rospy.set_param(f"{DRIVER}/config_file", "")
                self.assertTrue(self.reload().success)

    def test_shutdown_behaviour_of_a_stopped_driver(self) -> None:
        """A second driver on its own emulator, stopped with SIGINT, for each shutdown behaviour."""
        for behaviour, torque_after in (("torque_off", False), ("hold", True)):
            self._stop_a_driver(behaviour, torque_after)

    def _stop_a_driver(self, behaviour: str, torque_after: bool) -> None:
        name = f"shutdown_{behaviour}"
        link = f"{self.link}_{behaviour}"
        sim = DynamixelSim.from_arm_config(self.config, link=link, return_delay_us=0)
        sim.start()
        servo = sim.bus.servo(1)
        try:
            rospy.set_param(f"/{name}/bus", dict(rospy.get_param(f"{DRIVER}/bus"), shutdown=behaviour))
            rospy.set_param(f"/{name}/joints", rospy.get_param(f"{DRIVER}/joints"))
            rospy.set_param(f"/{name}/port", link)
            topics = ("joint_states", "motor_states", "joint_command")
            remaps = [f"/bento/{t}:=/{name}/{t}" for t in topics] + [f"/diagnostics:=/{name}/diagnostics"]
            executable = roslib.packages.find_node("bento_controller", "bento_controller")[0]
            proc = subprocess.Popen([sys.executable, executable, f"__name:={name}", *remaps])
            try:
                self.assertTrue(wait_for(lambda: all(s.torque_enabled for s in sim.bus.servos),
                                         "all(s.torque_enabled for s in sim.bus.servos)"))
                mover = rospy.Publisher(f"/{name}/joint_command", JointCommand, queue_size=1)
                self.assertTrue(wait_for(lambda: mover.get_num_connections() > 0,
                                         "mover.get_num_connections() > 0"))

                def moving_up() -> bool:  # keeps the velocity command alive until the servo has it
                    mover.publish(command(["shoulder_rotation"], [JointCommand.VELOCITY], [], [0.3]))
                    return servo.goal_position == 3073

                self.assertTrue(wait_for(moving_up, "moving_up"))
                proc.send_signal(signal.SIGINT)
                self.assertEqual(proc.wait(timeout=TIMEOUT), 0)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
            self.assertTrue(all(s.torque_enabled == torque_after for s in sim.bus.servos), behaviour)
            if not torque_after:  # every goal where the joint stopped, not at the limit it was heading for
                reach = [j.tolerance / RAD_PER_TICK for j in self.arm.joints]
                stops = [(s.goal_position, s.present_position) for s in sim.bus.servos]
                self.assertTrue(all(abs(g - p) <= r for (g, p), r in zip(stops, reach)), stops)
            if torque_after:
                self.assertTrue(wait_for(lambda: servo.goal_position < 3073 and not servo.moving,
                                         "servo.goal_position < 3073 and not servo.moving"))
        finally:
            sim.stop()


if __name__ == "__main__":
    rostest.rosrun("bento_controller", "bento_controller_node", BentoControllerNodeTest)
