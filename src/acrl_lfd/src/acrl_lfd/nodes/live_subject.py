"""live_subject: the virtual subject in real time, closing the loop through the emulated hardware.

Subscribes  /bento/joint_states (the emulated elbow it watches)
Publishes   <trigno_sim>/activation (delsys_trigno/Activation) or <myo_sim>/activation (myo_ros/Activation):
            the muscle activity that drives the elbow through bento_trigno; <trigno_sim>/roll
            (delsys_trigno/Roll): the training wrist's roll; <glove_sim>/hand (sensor_msgs/JointState):
            its glove hand; ~intent (sensor_msgs/JointState): the elbow angle it aims for and the learned
            joints' noise-free demonstrated angles, for plots and tests
Parameters  ~emg (trigno | myo), ~emg_config (the proportional-control preset; empty: lfd.yaml's),
            ~config (YAML merged over subject.yaml; empty: none), ~seed (-1: subject.yaml's),
            ~trigno_sim, ~myo_sim, ~glove_sim (the emulators' node names)
The schedule starts with the first elbow state it sees.
"""

from __future__ import annotations

import rospy
from sensor_msgs.msg import JointState

from acrl_lfd.config import load_config, package_config_path
from acrl_lfd.subject.live_emg import myo_muscles, trigno_muscles
from acrl_lfd.subject.live_subject import LiveSubject
from acrl_lfd.subject.virtual_subject import VirtualSubject
from bento_common.nodes.run import run_node
from bento_common.validation import ConfigError
from cyberglove.joints import GLOVE_18_JOINT_NAMES
from delsys_trigno.emulator.sim_signal import DEFAULTS as TRIGNO_SIM_SYNTHETIC
from delsys_trigno.msg import Activation as TrignoActivation
from delsys_trigno.msg import Roll
from myo_ros.msg import Activation as MyoActivation


class LiveSubjectNode:
    def __init__(self) -> None:
        self.emg = rospy.get_param("~emg", "trigno")
        if self.emg not in ("trigno", "myo"):
            raise ConfigError([f"~emg must be trigno or myo, got {self.emg!r}"], rospy.get_name())
        lfd = load_config("lfd.yaml")
        subject = VirtualSubject(load_config("subject.yaml", rospy.get_param("~config", "") or None), lfd)
        control = rospy.get_param("~emg_config", "") or package_config_path(
            "bento_teleop", lfd["proportional_control"])
        seed = int(rospy.get_param("~seed", -1))
        self.subject = LiveSubject(subject, control, None if seed < 0 else seed)
        self.elbow_joint = subject.elbow_joint
        self.imu_sensor = subject.mapping.imu_sensor
        trigno_sim = rospy.get_param("~trigno_sim", "/trigno_sim")
        myo_sim = rospy.get_param("~myo_sim", "/myo_sim")
        if self.emg == "trigno":
            synthetic = rospy.get_param(trigno_sim + "/synthetic", TRIGNO_SIM_SYNTHETIC)
            self.muscles = trigno_muscles(self.subject.channels, synthetic)
            self.activation_pub = rospy.Publisher(trigno_sim + "/activation", TrignoActivation, queue_size=10)
        else:
            self.muscles = myo_muscles(self.subject.channels)
            self.activation_pub = rospy.Publisher(myo_sim + "/activation", MyoActivation, queue_size=10)
        self.roll_pub = rospy.Publisher(trigno_sim + "/roll", Roll, queue_size=10)
        self.hand_pub = rospy.Publisher(rospy.get_param("~glove_sim", "/glove_sim") + "/hand", JointState,
                                        queue_size=10)
        self.intent_pub = rospy.Publisher("~intent", JointState, queue_size=10)
        self.elbow: float | None = None
        self.start: float | None = None
        rospy.Subscriber("/bento/joint_states", JointState, self.on_joint_states, queue_size=1,
                         tcp_nodelay=True)
        rospy.Timer(rospy.Duration(1.0 / self.subject.rate), self.on_step)
        rospy.loginfo("live_subject: seed %d, %s EMG on channels %s, wrist roll on Trigno sensor %d, %.0f Hz",
                      self.subject.seed, self.emg, [c.name for c in self.subject.channels], self.imu_sensor,
                      self.subject.rate)

    def on_joint_states(self, msg: JointState) -> None:
        if self.elbow_joint in msg.name:
            self.elbow = msg.position[list(msg.name).index(self.elbow_joint)]
            if self.start is None:
                self.start = rospy.get_time()
                rospy.loginfo("live_subject: the elbow is at %.3f rad: the demonstration begins", self.elbow)

    def on_step(self, _event) -> None:
        now = rospy.Time.now()
        t = 0.0 if self.start is None else now.to_sec() - self.start
        step = self.subject.step(t, self.elbow)
        if self.emg == "trigno":
            levels = self.muscles.levels(step.emg_std)
            self.activation_pub.publish(TrignoActivation(sensors=self.muscles.sensors, levels=levels))
        else:
            self.activation_pub.publish(MyoActivation(levels=self.muscles.all_slots(step.emg_std)))
        self.roll_pub.publish(Roll(sensors=[self.imu_sensor], rolls=[step.roll]))
        hand = JointState(name=list(GLOVE_18_JOINT_NAMES), position=step.glove.tolist())
        hand.header.stamp = now
        self.hand_pub.publish(hand)
        intent = JointState(name=[self.elbow_joint, *self.subject.mapping.JOINTS],
                            position=[step.intent, *step.targets.tolist()])
        intent.header.stamp = now
        self.intent_pub.publish(intent)


def main() -> None:
    run_node("live_subject", LiveSubjectNode, errors=(ValueError,))
