"""acrl_policy: ACRL policies driving the arm's learned joints, learning online (Phase II) or deployed (III).

Subscribes  /trigno/emg (delsys_trigno/EmgBatch), /bento/joint_states (sensor_msgs/JointState),
            /lfd/targets (sensor_msgs/JointState; the reward, needed while learning)
Publishes   /bento/joint_command (bento_controller/JointCommand, VELOCITY for the learned joints, every
            update period; zero when disabled, when an input is stale and at shutdown),
            /acrl/<joint>/step (acrl_lfd/LearnerStep, one per update), /lfd/emg_features
            (acrl_lfd/EmgFeatures, per EMG batch: what the learners see of it), /diagnostics
Services    ~enable (std_srvs/SetBool: false = zero velocity), ~save (std_srvs/Trigger: write ~save_to now)
Parameters  ~policy (a policy file from train, or from this node; empty: fresh learners of ~preset, only
            with ~learning), ~preset (default lfd.yaml's training.preset), ~learning (default false),
            ~action (mean | sample, when not learning; default mean), ~config (a YAML merged over
            lfd.yaml), ~arm_config (the arm configuration whose limits bound the joints; default
            lfd.yaml's arm_config), ~save_to (where the policy is saved while learning: every
            ~save_period [s] and at shutdown), ~stale_timeout [s] (0.3), ~limit_margin [rad] (0.02),
            ~enabled (true), ~seed (0), ~diagnostics_period [s] (1)
A policy file that does not match the configuration (joints, EMG sensors and smoothing, state ranges,
joint limits, update timing, tile coding) is refused before anything is published: the node logs every
difference and exits with status 1.
"""

from __future__ import annotations

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, SetBoolResponse, Trigger, TriggerResponse

from acrl_lfd.agent.policy import PolicyError
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.config import load_config
from acrl_lfd.msg import EmgFeatures, LearnerStep
from acrl_lfd.nodes import save_reply
from acrl_lfd.runtime.live_inputs import EMG_FEATURES
from acrl_lfd.runtime.live_policy import (
    DEFAULT_STALE_TIMEOUT,
    LivePolicy,
    Tick,
    fresh_policy,
    load_checked_policy,
)
from bento_common.diagnostics import to_diagnostic_array
from bento_common.nodes.run import run_node
from bento_controller.msg import JointCommand
from delsys_trigno.msg import EmgBatch

NAME = "acrl_policy"


class AcrlPolicyNode:
    def __init__(self) -> None:
        config = load_config("lfd.yaml", rospy.get_param("~config", "") or None, None)
        arm_config = rospy.get_param("~arm_config", "") or config["arm_config"]
        joints = list(config["learned_joints"])
        limits = arm_joint_limits(arm_config, [*joints, config["elbow_joint"]])
        learning = bool(rospy.get_param("~learning", False))
        seed = int(rospy.get_param("~seed", 0))
        path = rospy.get_param("~policy", "")
        if path:
            policy = load_checked_policy(path, config, limits, seed=seed)
        elif learning:
            preset = rospy.get_param("~preset", "") or config["training"]["preset"]
            policy = fresh_policy(config, preset, limits, seed)
        else:
            raise ValueError("~policy is empty: deploying needs a policy file (~learning starts fresh ones)")
        self.live = LivePolicy(
            policy,
            config,
            limits,
            learn=learning,
            stale_timeout=rospy.get_param("~stale_timeout", DEFAULT_STALE_TIMEOUT),
            limit_margin=float(rospy.get_param("~limit_margin", 0.02)),
            action=rospy.get_param("~action", "mean"),
            seed=seed,
        )
        self.live.set_enabled(bool(rospy.get_param("~enabled", True)))
        self.save_to = rospy.get_param("~save_to", "")
        self.joints = self.live.joints
        self.command = JointCommand(name=self.joints, mode=[JointCommand.VELOCITY] * len(self.joints),
                                    position=[0.0] * len(self.joints))
        self.command_pub = rospy.Publisher("/bento/joint_command", JointCommand, queue_size=1)
        self.step_pubs = [rospy.Publisher(f"/acrl/{j}/step", LearnerStep, queue_size=10) for j in self.joints]
        self.diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=5)
        self.features = EmgFeatures(name=list(EMG_FEATURES))
        self.features_pub = rospy.Publisher("/lfd/emg_features", EmgFeatures, queue_size=20)
        rospy.Subscriber("/trigno/emg", EmgBatch, self.on_emg, queue_size=20)
        rospy.Subscriber("/bento/joint_states", JointState, self.on_joint_states, queue_size=5)
        rospy.Subscriber("/lfd/targets", JointState, self.on_targets, queue_size=5)
        rospy.Service("~enable", SetBool, self.on_enable)
        rospy.Service("~save", Trigger, self.on_save)
        rospy.loginfo("%s: %s %s (%s preset) on %s, every %.3f s%s", NAME,
                      "learning" if learning else "deploying", path or "fresh learners",
                      policy.metadata["preset"], ", ".join(self.joints), self.live.period,
                      f", saving to {self.save_to}" if learning and self.save_to else "")
        rospy.Timer(rospy.Duration(self.live.period), self.on_update)
        rospy.Timer(rospy.Duration(float(rospy.get_param("~diagnostics_period", 1.0))), self.on_diagnostics)
        if learning and self.save_to:
            rospy.Timer(rospy.Duration(float(rospy.get_param("~save_period", 60.0))), self.on_save_timer)
        rospy.on_shutdown(self.on_shutdown)

    def on_emg(self, msg: EmgBatch) -> None:
        inputs = self.live.inputs
        if inputs.on_emg(msg.sensor_ids, msg.data, msg.samples, rospy.get_time()):
            self.features.header.stamp = msg.header.stamp
            self.features.value, self.features.normalized = inputs.emg_features()
            self.features_pub.publish(self.features)

    def on_joint_states(self, msg: JointState) -> None:
        self.live.inputs.on_joint_states(msg.name, msg.position, msg.velocity, rospy.get_time())

    def on_targets(self, msg: JointState) -> None:
        self.live.inputs.on_targets(msg.name, msg.position, rospy.get_time())

    def on_update(self, _event: object) -> None:
        tick = self.live.tick(rospy.get_time())
        self.send(tick.commands)
        if tick.active:
            self.publish_steps(tick)

    def send(self, velocities: object) -> None:
        self.command.header.stamp = rospy.Time.now()
        self.command.velocity = [float(v) for v in velocities]
        self.command_pub.publish(self.command)

    def publish_steps(self, tick: Tick) -> None:
        record, stamp = tick.stepped, rospy.Time.now()
        for j, (joint, pub) in enumerate(zip(self.joints, self.step_pubs)):
            msg = LearnerStep(joint=joint, state=record["state"][j])
            msg.header.stamp = stamp
            for key in ("mu", "sigma", "action", "reward", "value", "td_error", "target", "angle"):
                setattr(msg, key, record[key][j])
            pub.publish(msg)

    def on_diagnostics(self, _event: object) -> None:
        statuses = self.live.statuses(rospy.get_time(), f"{NAME}: {rospy.get_name()}")
        self.diag_pub.publish(to_diagnostic_array(statuses, rospy.Time.now()))

    def on_enable(self, request: object) -> SetBoolResponse:
        self.live.set_enabled(request.data)
        rospy.loginfo("%s: %s", NAME, "enabled" if request.data else "disabled: zero velocity")
        return SetBoolResponse(success=True, message="enabled" if request.data else "disabled")

    def save(self) -> str:
        self.live.policy_to_save().save(self.save_to)
        return self.save_to

    def on_save(self, _request: object) -> TriggerResponse:
        return save_reply(self.save, self.save_to, "save_to")

    def on_save_timer(self, _event: object) -> None:
        try:
            self.save()
        except OSError as error:
            rospy.logerr("%s: cannot save the policy: %s", NAME, error)

    def on_shutdown(self) -> None:
        self.live.set_enabled(False)
        self.send([0.0] * len(self.joints))
        if self.live.learn and self.save_to and self.live.updates:
            try:
                rospy.loginfo("%s: policy saved to %s", NAME, self.save())
            except OSError as error:
                rospy.logerr("%s: cannot save the policy: %s", NAME, error)


def main() -> None:
    run_node(NAME, AcrlPolicyNode, errors=(PolicyError, ValueError, KeyError))
