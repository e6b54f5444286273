"""vision_features: which of the task's objects the camera sees, from HSV colour ranges.

Subscribes  image (sensor_msgs/Image, rgb8, bgr8, mono8, rgba8 or bgra8; remap it to the camera)
Publishes   /vision/object (acrl_lfd/VisionObject): the object ("none" when no object has enough pixels),
            its signal value and every object's pixel fraction, stamped with the frame's stamp
            /vision/debug_image (sensor_msgs/Image, bgr8): the masks over the dimmed frame, drawn only
            while someone subscribes (rqt_image_view)
            /diagnostics: frame rates, processing time, rejected frames
Parameters  ~config (vision YAML; default the package's config/vision.yaml)
            ~downscale (int, shrink frames before counting; default the file's), ~skip (frames dropped
            between two processed ones; default the file's), ~budget [s] (processing time per frame
            that counts as keeping up; default 0.02 for 50 frames/s), ~diagnostics_period [s]
"""

from __future__ import annotations

import time

import rospy
from cv_bridge import CvBridge, CvBridgeError
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Image

from acrl_lfd.config import package_config_path
from acrl_lfd.msg import VisionObject
from acrl_lfd.vision.config import load_vision_config
from acrl_lfd.vision.image import FrameError
from acrl_lfd.vision.monitor import FrameMonitor
from acrl_lfd.vision.objects import FrameSkipper, ObjectDetector
from acrl_lfd.vision.overlay import mask_overlay
from bento_common.diagnostics import to_diagnostic_array
from bento_common.nodes.run import run_node


class VisionFeaturesNode:
    def __init__(self) -> None:
        path = rospy.get_param("~config", "") or package_config_path("acrl_lfd", "vision.yaml")
        self.config = load_vision_config(path)
        downscale = int(rospy.get_param("~downscale", self.config.downscale))
        skip = int(rospy.get_param("~skip", self.config.skip))
        self.detector = ObjectDetector(self.config, downscale)
        self.skipper = FrameSkipper(skip)
        self.monitor = FrameMonitor(budget=float(rospy.get_param("~budget", 0.02)))
        self.bridge = CvBridge()
        self.object_pub = rospy.Publisher("/vision/object", VisionObject, queue_size=10)
        self.debug_pub = rospy.Publisher("/vision/debug_image", Image, queue_size=1)
        self.diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=5)
        rospy.loginfo("vision_features: %s from %s, downscale %d, skip %d", ", ".join(self.config.names),
                      path, downscale, skip)
        # One frame queued and a large buffer: a slow consumer drops old frames instead of lagging.
        self.sub = rospy.Subscriber("image", Image, self.on_image, queue_size=1, buff_size=2 ** 24)
        rospy.Timer(rospy.Duration(float(rospy.get_param("~diagnostics_period", 1.0))), self.on_diagnostics)

    def on_image(self, msg: Image) -> None:
        self.monitor.received(time.monotonic())
        if not self.skipper():
            return
        start = time.perf_counter()
        want_debug = self.debug_pub.get_num_connections() > 0
        try:
            frame = self.bridge.imgmsg_to_cv2(msg, desired_encoding="passthrough")
            detection = self.detector.detect(frame, msg.encoding, keep_masks=want_debug)
        except (CvBridgeError, FrameError, TypeError, ValueError) as error:
            self.monitor.failed(str(error))
            rospy.logwarn_throttle(5.0, f"vision_features: frame rejected: {error}")
            return
        out = VisionObject(header=msg.header, object=detection.object, id=detection.id,
                           name=detection.names, fraction=[float(f) for f in detection.fractions])
        self.object_pub.publish(out)
        self.monitor.processed(time.monotonic(), time.perf_counter() - start)
        if want_debug:
            debug = self.bridge.cv2_to_imgmsg(mask_overlay(detection, self.config), encoding="bgr8")
            debug.header = msg.header
            self.debug_pub.publish(debug)

    def on_diagnostics(self, _event: object) -> None:
        status = self.monitor.status(time.monotonic(), hardware_id=self.sub.resolved_name)
        self.diag_pub.publish(to_diagnostic_array([status], rospy.Time.now()))


def main() -> None:
    run_node("vision_features", VisionFeaturesNode, errors=(ValueError,))
