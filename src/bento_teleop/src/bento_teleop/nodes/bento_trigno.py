"""bento_trigno: EMG (Delsys Trigno or Thalmic Myo) -> proportional Bento Arm joint velocities.

Subscribes  /trigno/emg (delsys_trigno/EmgBatch), or with the preset's source myo: /myo_emg
            (myo_ros/EmgArray, one sample of the 8 pods per message)
Publishes   /bento/joint_command (bento_controller/JointCommand, VELOCITY, at the preset's rate; zero
            when EMG stops arriving), ~processed (bento_controller/EmgProcessed), /diagnostics
Services    ~save_config (std_srvs/Trigger): write the tuned gains/thresholds/maxima to ~save_file
Reconfigure gain/threshold/max per channel slot (bento_teleop/BentoTrigno.cfg)
Parameters  ~config_file (the preset YAML), ~save_file (read at each save; empty: ~config_file),
            ~diagnostics_rate [Hz]
"""

from __future__ import annotations

import rospy
from rospy.numpy_msg import numpy_msg
from std_srvs.srv import Trigger, TriggerResponse

from bento_common.nodes.run import run_node
from bento_controller.msg import EmgProcessed, JointCommand
from bento_teleop.cfg import BentoTrignoConfig
from bento_teleop.mapping.emg_config import load_mapping, save_mapping
from bento_teleop.mapping.emg_sources import MYO
from bento_teleop.mapping.trigno_loop import RECONFIGURE_SLOTS, TrignoCommandLoop
from bento_teleop.nodes.mapping_node import MappingNode
from delsys_trigno.msg import EmgBatch
from myo_ros.msg import EmgArray


class BentoTrignoNode(MappingNode):
    name = "bento_trigno"

    def __init__(self) -> None:
        super().__init__()
        self.mapping = load_mapping(self.config_file)
        self.loop = TrignoCommandLoop(self.mapping)
        self.command_pub = rospy.Publisher("/bento/joint_command", JointCommand, queue_size=1)
        self.processed_pub = rospy.Publisher("~processed", EmgProcessed, queue_size=1)
        self.start_tuning(BentoTrignoConfig, RECONFIGURE_SLOTS)
        self.save_service = rospy.Service("~save_config", Trigger, self.on_save)
        source = self.mapping.source
        if source.type == MYO:
            self.emg_sub = rospy.Subscriber(source.topic, EmgArray, self.on_myo_emg, queue_size=400,
                                            tcp_nodelay=True)
        else:
            self.emg_sub = rospy.Subscriber(
                source.topic, numpy_msg(EmgBatch), self.on_emg, queue_size=50, tcp_nodelay=True
            )
        self.command_timer = rospy.Timer(rospy.Duration(1.0 / self.mapping.rate), self.on_command_tick)
        self.start_diagnostics()
        rospy.on_shutdown(self.on_shutdown)
        rospy.loginfo(
            "bento_trigno: %s on %s -> %s at %.0f Hz, stale after %.3f s (preset %s)",
            ", ".join(self.mapping.channel_names),
            source.topic,
            ", ".join(self.mapping.joint_names),
            self.mapping.rate,
            self.mapping.stale_timeout,
            self.config_file,
        )

    def on_emg(self, msg: EmgBatch) -> None:
        with self.lock:
            accepted = self.loop.on_batch(
                msg.data,
                msg.samples,
                bytearray(msg.sensor_ids),
                msg.first_sample,
                msg.rate,
                msg.header.stamp.to_sec(),
                rospy.get_time(),
            )
            error = self.loop.last_error
        if not accepted:
            rospy.logwarn_throttle(5.0, f"bento_trigno: rejected an EMG batch: {error}")

    def on_myo_emg(self, msg: EmgArray) -> None:
        with self.lock:
            accepted = self.loop.on_myo_sample(msg.data, msg.header.seq, msg.header.stamp.to_sec(),
                                               rospy.get_time())
            error = self.loop.last_error
        if not accepted:
            rospy.logwarn_throttle(5.0, f"bento_trigno: rejected a Myo EMG sample: {error}")

    def on_command_tick(self, _event: rospy.timer.TimerEvent) -> None:
        with self.lock:
            was_live = self.loop.live
            command = self.loop.command(rospy.get_time())
            smoothed, amplified, outputs = (
                self.mapping.smoothed,
                self.mapping.amplified,
                self.mapping.outputs(),
            )
            thresholds, maxima = self.mapping.thresholds, self.mapping.maxima
        if was_live and not command.live:
            rospy.logwarn(
                "bento_trigno: no EMG for %.3f s: commanding zero velocity", self.mapping.stale_timeout
            )
        elif command.live and not was_live:
            rospy.loginfo("bento_trigno: EMG is arriving: proportional control active")
        stamp = rospy.Time.from_sec(command.emg_time) if command.emg_time is not None else rospy.Time.now()
        out = JointCommand()
        out.header.stamp = stamp
        out.name = command.names
        out.mode = [JointCommand.VELOCITY] * len(command.names)
        out.position = [0.0] * len(command.names)
        out.velocity = [float(v) for v in command.velocities]
        self.command_pub.publish(out)
        processed = EmgProcessed()
        processed.header.stamp = stamp
        processed.name = self.mapping.channel_names
        processed.smoothed, processed.amplified, processed.output = (
            list(smoothed),
            list(amplified),
            list(outputs),
        )
        processed.threshold, processed.maximum = list(thresholds), list(maxima)
        self.processed_pub.publish(processed)

    def on_save(self, _request) -> TriggerResponse:
        # Read at call time, so `rosparam set /bento_trigno/save_file ...` picks another target.
        target = rospy.get_param("~save_file", "") or self.config_file
        with self.lock:
            try:
                save_mapping(target, self.mapping)
            except (OSError, ValueError) as error:
                rospy.logerr("bento_trigno: could not save %s: %s", target, error)
                return TriggerResponse(success=False, message=f"could not save {target}: {error}")
        rospy.loginfo("bento_trigno: saved the tuned mapping to %s", target)
        return TriggerResponse(success=True, message=f"saved {target}")

    def on_shutdown(self) -> None:
        self.command_timer.shutdown()
        names = self.mapping.joint_names
        stop = JointCommand(name=names, mode=[JointCommand.VELOCITY] * len(names))
        stop.position, stop.velocity = [0.0] * len(names), [0.0] * len(names)
        stop.header.stamp = rospy.Time.now()
        try:
            self.command_pub.publish(stop)
        except rospy.ROSException as error:
            rospy.logwarn("bento_trigno: could not send the final zero command: %s", error)


def main() -> None:
    run_node("bento_trigno", BentoTrignoNode)
