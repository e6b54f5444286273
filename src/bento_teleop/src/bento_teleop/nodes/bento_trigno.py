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

import threading

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from dynamic_reconfigure.server import Server
from rospy.numpy_msg import numpy_msg
from std_srvs.srv import Trigger, TriggerResponse

from bento_common.diagnostics import to_diagnostic_array
from bento_common.validation import ConfigError
from bento_controller.exit_status import EXIT_BAD_CONFIG
from bento_controller.msg import EmgProcessed, JointCommand
from bento_teleop.cfg import BentoTrignoConfig
from bento_teleop.mapping.emg_config import load_mapping, save_mapping
from bento_teleop.mapping.emg_sources import MYO
from bento_teleop.mapping.trigno_loop import (
    TrignoCommandLoop,
    apply_reconfigure,
    channel_slots,
    reconfigure_values,
)
from delsys_trigno.msg import EmgBatch
from myo_ros.msg import EmgArray


class BentoTrignoNode:
    def __init__(self) -> None:
        if not rospy.has_param("~config_file"):
            raise ConfigError(["parameter ~config_file (the bento_trigno preset YAML) is not set"])
        self.config_file = rospy.get_param("~config_file")
        self.mapping = load_mapping(self.config_file)
        diagnostics_rate = float(rospy.get_param("~diagnostics_rate", 1.0))
        if not diagnostics_rate > 0:
            raise ConfigError([f"parameter ~diagnostics_rate must be > 0 Hz, got {diagnostics_rate!r}"])
        self.loop = TrignoCommandLoop(self.mapping)
        self.lock = threading.Lock()
        self.slots = channel_slots(BentoTrignoConfig.defaults)
        if len(self.mapping.channels) > self.slots:
            rospy.logwarn("bento_trigno: only the first %d channels are tunable online", self.slots)

        self.command_pub = rospy.Publisher("/bento/joint_command", JointCommand, queue_size=1)
        self.processed_pub = rospy.Publisher("~processed", EmgProcessed, queue_size=1)
        self.diagnostics_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        # The YAML is the start-up truth: seed the reconfigure parameters from it before the server
        # reads them, so values left on the parameter server by an earlier run do not win.
        for name, value in reconfigure_values(self.mapping, self.slots).items():
            rospy.set_param("~" + name, value)
        self.reconfigure = Server(BentoTrignoConfig, self.on_reconfigure)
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
        self.diagnostics_timer = rospy.Timer(rospy.Duration(1.0 / diagnostics_rate), self.on_diagnostics)
        rospy.on_shutdown(self.on_shutdown)
        rospy.loginfo(
            "bento_trigno: %s on %s -> %s at %.0f Hz, watchdog %.3f s (preset %s)",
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

    def on_reconfigure(self, config, _level):
        with self.lock:
            config, errors = apply_reconfigure(self.mapping, config, self.slots)
        for error in errors:
            rospy.logwarn("bento_trigno: reconfigure refused: %s", error)
        return config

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

    def on_diagnostics(self, _event: rospy.timer.TimerEvent) -> None:
        with self.lock:
            status = self.loop.status(rospy.get_time())
        self.diagnostics_pub.publish(to_diagnostic_array([status], rospy.Time.now()))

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
    rospy.init_node("bento_trigno")
    try:
        BentoTrignoNode()
    except ConfigError as error:
        rospy.logfatal("bento_trigno: %s", error)
        raise SystemExit(EXIT_BAD_CONFIG) from None
    rospy.spin()
