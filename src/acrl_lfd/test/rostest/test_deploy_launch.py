#!/usr/bin/env python3
"""deploy.launch sim:=true on the held-out fixture session: the policy tracks the targets as `evaluate`
predicts, a stale EMG stops the learned joints, and a policy file that does not fit is refused."""

from __future__ import annotations

import os
import sys
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from std_srvs.srv import SetBool

from delsys_trigno.msg import EmgBatch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_support import (
    ELBOW,
    JOINTS,
    Arm,
    begin,
    fixture,
    predicted_error,
    predicted_from_steps,
    roslaunch,
    sim_link,
    step_rate,
    tracking_error,
)

from acrl_lfd.agent.policy import Policy
from bento_common.launcher import Child
from bento_common.waiting import Inbox, wait_for

SECONDS = 20.0  # of demo_test.bag deployed
STILL = 0.005  # [rad]: a joint under zero velocity moves less than this (encoder ticks are 0.0015 rad)


class TestDeployLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        cls.policy, out = begin("test_deploy_launch", "demo_policy.npz")
        trained = Policy.load(cls.policy)
        metadata = dict(trained.metadata)
        metadata["normalization"] = dict(metadata["normalization"], emg_differential=[-0.001, 0.001])
        cls.wrong = os.path.join(out, "wrong_range.npz")
        Policy(metadata, trained.coder, trained.learners).save(cls.wrong)

    def deploy(self, policy: str, name: str) -> Child:
        return roslaunch("deploy.launch", sim="true", policy=policy, bag=fixture("demo_test.bag"),
                      duration=SECONDS, sim_link=sim_link(name))

    def test_a_policy_that_does_not_fit_leaves_the_arm_still(self) -> None:
        launch = self.deploy(self.wrong, "deploy_wrong")
        arm = Arm()
        try:
            # the refusal is on the node's screen output (a node that exits at once may not reach /rosout)
            refused = wait_for(lambda: [line for line in launch.output().splitlines()
                                        if "refusing to start" in line], "acrl_policy's refusal", 90.0)[0]
            self.assertIn("does not match the configuration", refused)
            self.assertIn("normalization.emg_differential", refused)
            wait_for(lambda: "[acrl_policy-" in launch.output() and "exit code 2" in launch.output(),
                     "acrl_policy to exit with status 2", 30.0)
            first = arm.wait_states()
            start = arm.angles(first, [ELBOW, *JOINTS])
            # the player waits for a subscriber of /lfd/targets: with the policy refused, this test is it
            from sensor_msgs.msg import JointState
            targets = rospy.Subscriber("/lfd/targets", JointState, lambda _m: None)
            # later evidence: the session's EMG moves the elbow through bento_trigno
            arm.states.wait_message(lambda m: abs(arm.angles(m, [ELBOW])[0] - start[0]) > 0.15,
                                    "the elbow to move with the session's EMG", 60.0)
            moved = max(np.abs(arm.angles(m, JOINTS) - start[1:]).max() for m in arm.states.items())
            self.assertLess(moved, STILL, "a learned joint moved without a policy")
            publishers = dict(rosgraph.Master("/test").getSystemState()[0]).get("/bento/joint_command", [])
            self.assertNotIn("/acrl_policy", publishers)
            targets.unregister()
        finally:
            arm.close()
            launch.stop()

    def test_deployed_joints_track_as_evaluate_predicts_and_stop_when_the_emg_goes_stale(self) -> None:
        diagnostics, emg = Inbox(), Inbox()
        rospy.Subscriber("/diagnostics", DiagnosticArray, diagnostics, queue_size=100)
        launch = self.deploy(self.policy, "deploy_good")
        arm = Arm()
        try:
            for joint in JOINTS:
                arm.steps[joint].wait_count(1, f"{joint}'s first step", 90.0)
            rospy.Subscriber("/trigno/emg", EmgBatch, emg, queue_size=1000)
            first = emg.wait_count(1, "the session's EMG", 30.0)[0].header.stamp.to_sec()
            # the session's last EMG (it ends after SECONDS), then the node's report that the EMG is stale
            emg.wait_message(lambda m: m.header.stamp.to_sec() > first + SECONDS - 1.0,
                             "the end of the session's EMG", SECONDS * 4 + 30.0)
            ended = diagnostics.mark()

            def stopped(msg: DiagnosticArray) -> bool:
                return any(s.level == 3 and "emg" in s.message and "acrl_policy" in s.name
                           for s in msg.status)

            diagnostics.wait_message(stopped, "acrl_policy to report the EMG stale", 30.0, since=ended)
            steps = {j: arm.steps[j].items() for j in JOINTS}
            held = arm.states.mark()
            rest = arm.angles(arm.states.latest(), JOINTS)
            # later evidence: a second of joint states after the stop
            arm.states.wait_count(50, "a second of joint states after the stop", 30.0, since=held)

            deployed = np.array([tracking_error(steps[j]) for j in JOINTS])
            # what `evaluate` predicts on the inputs the policy had on the arm, and on the recorded session
            # (the joints starting where the arm had them)
            bag = fixture("demo_test.bag")
            predicted = predicted_from_steps(self.policy, bag, steps)
            recorded = predicted_error(self.policy, bag, SECONDS, start=[steps[j][0].angle for j in JOINTS])
            rates = [step_rate(steps[j]) for j in JOINTS]
            rospy.loginfo("deployed error %s; evaluate predicts %s on the same inputs, %s on the recorded "
                          "session; %s steps at %s Hz", deployed.round(4), predicted.round(4),
                          recorded.round(4), [len(steps[j]) for j in JOINTS], np.round(rates, 2))
            for joint, rate in zip(JOINTS, rates):  # a starved CPU delays some timer ticks: 22.6 Hz measured
                self.assertAlmostEqual(rate, 25.0, delta=2.5, msg=f"{joint}: {rate:.2f} Hz")
            # On the same inputs the simulated joints differ from the emulated arm only by the servo (speed
            # and acceleration, whole ticks) and the latency between a command and the angle it gives: the
            # deployed error is within 30 % plus 0.02 rad of the prediction.
            np.testing.assert_array_less(np.abs(deployed - predicted), 0.3 * predicted + 0.02)
            # On the recorded session the inputs differ too: the replayed EMG drives the elbow open-loop
            # (velocity control from wherever the arm starts, no subject correcting it), so the elbow and
            # the state the policy sees drift from the recording's; measured 2.2-3.6 times the prediction.
            np.testing.assert_array_less(deployed, 5.0 * recorded + 0.02)

            after = [arm.angles(m, JOINTS) for m in arm.states.items(held)]
            self.assertLess(np.abs(np.array(after) - rest).max(), STILL, "a joint moved with the EMG stale")
            self.assertEqual({j: len(arm.steps[j]) for j in JOINTS}, {j: len(steps[j]) for j in JOINTS},
                             "the policy stepped with the EMG stale")
            enable = rospy.ServiceProxy("/acrl_policy/enable", SetBool)
            self.assertTrue(enable(False).success)
            diagnostics.wait_message(
                lambda m: any(s.level == 1 and "disabled" in s.message for s in m.status), "disabled", 10.0)
        finally:
            arm.close()
            launch.stop()


if __name__ == "__main__":
    rostest.rosrun("acrl_lfd", "deploy_launch", TestDeployLaunch)
