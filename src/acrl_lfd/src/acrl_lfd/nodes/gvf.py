"""gvf: a Horde of general value functions learning online, on a fixed update period.

Subscribes  the topics of the GVF file's signals: sensor_msgs/JointState (/bento/joint_states,
            /lfd/targets), acrl_lfd/VisionObject (/vision/object), myo_ros/EmgArray (/myo_emg)
Publishes   /gvf/predictions (acrl_lfd/GvfPredictions): names, cumulants, gamma, timescale, raw and
            normalized predictions, after every update; /diagnostics
Services    ~save_weights (std_srvs/Trigger): write the weights to ~save_weights now
Parameters  ~config (GVF YAML; default the package's config/gvf.yaml), ~without (a signal name: add a
            copy of every GVF without it, e.g. "object"), ~load_weights, ~save_weights (npz + json base
            path; saved also at shutdown), ~stale_timeout [s] (default 0.5), ~diagnostics_period [s]
The timer runs on ROS time, so with a bag played with --clock and /use_sim_time the GVFs update on the
recording's clock.
"""

from __future__ import annotations

import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger, TriggerResponse

from acrl_lfd.config import package_config_path
from acrl_lfd.msg import GvfPredictions, VisionObject
from acrl_lfd.nodes import save_reply
from acrl_lfd.prediction.config import load_horde_spec
from acrl_lfd.prediction.horde_set import PredictionSet
from acrl_lfd.prediction.replay import feed
from acrl_lfd.prediction.runner import DEFAULT_STALE_TIMEOUT, GvfRunner
from acrl_lfd.prediction.signals import SignalBoard
from bento_common.diagnostics import to_diagnostic_array
from bento_common.nodes.run import run_node

MESSAGE_TYPES = {"joint_state": JointState, "object": VisionObject}


def emg_type() -> type:
    from myo_ros.msg import EmgArray

    return EmgArray


class GvfNode:
    def __init__(self) -> None:
        path = rospy.get_param("~config", "") or package_config_path("acrl_lfd", "gvf.yaml")
        spec = load_horde_spec(path)
        without = rospy.get_param("~without", "")
        if without:
            spec = spec.without(without)
        self.horde = PredictionSet(spec)
        load = rospy.get_param("~load_weights", "")
        if load:
            self.horde.load(load)
            rospy.loginfo("gvf: weights loaded from %s (%d updates)", load, self.horde.updates)
        self.save_path = rospy.get_param("~save_weights", "")
        self.board = SignalBoard(spec)
        stale_timeout = rospy.get_param("~stale_timeout", DEFAULT_STALE_TIMEOUT)
        self.runner = GvfRunner(self.horde, self.board, stale_timeout)
        self.pub = rospy.Publisher("/gvf/predictions", GvfPredictions, queue_size=10)
        self.diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=5)
        self.message = GvfPredictions(
            name=self.horde.names,
            cumulant=self.horde.cumulant_names,
            gamma=self.horde.gamma.tolist(),
            timescale=self.horde.timescales().tolist(),
        )
        self.subs = []
        for topic, kind in spec.topics().items():
            msg_type = emg_type() if kind == "emg_differential" else MESSAGE_TYPES[kind]
            self.subs.append(rospy.Subscriber(topic, msg_type, self.on_message, (topic, kind), queue_size=50))
        rospy.Service("~save_weights", Trigger, self.on_save)
        rospy.loginfo(
            "gvf: %d GVFs (%s) in %d Hordes, every %.3f s, from %s",
            len(self.horde.names),
            ", ".join(self.horde.names),
            len(self.horde.groups),
            spec.update_period,
            path,
        )
        rospy.Timer(rospy.Duration(spec.update_period), self.on_update)
        rospy.Timer(rospy.Duration(float(rospy.get_param("~diagnostics_period", 1.0))), self.on_diagnostics)
        rospy.on_shutdown(self.on_shutdown)

    def on_message(self, msg: object, topic_kind: tuple) -> None:
        topic, kind = topic_kind
        feed(self.board, topic, kind, msg, rospy.get_time())

    def on_update(self, _event: object) -> None:
        start = time.perf_counter()
        now = rospy.get_time()
        if not self.runner.step(now):
            return
        self.message.header.stamp = rospy.Time.from_sec(now)
        self.message.prediction = self.horde.predictions().tolist()
        self.message.normalized = self.horde.normalized().tolist()
        self.pub.publish(self.message)
        self.runner.took(time.perf_counter() - start)

    def on_diagnostics(self, _event: object) -> None:
        status = self.runner.status(rospy.get_time())
        self.diag_pub.publish(to_diagnostic_array([status], rospy.Time.now()))

    def save(self) -> str:
        npz, _ = self.horde.save(self.save_path)
        return npz

    def on_save(self, _request: object) -> TriggerResponse:
        return save_reply(self.save, self.save_path, "save_weights")

    def on_shutdown(self) -> None:
        if self.save_path and self.horde.updates:
            try:
                rospy.loginfo("gvf: weights saved to %s", self.save())
            except OSError as error:
                rospy.logerr("gvf: cannot save the weights: %s", error)


def main() -> None:
    run_node("gvf", GvfNode, errors=(ValueError, KeyError))
