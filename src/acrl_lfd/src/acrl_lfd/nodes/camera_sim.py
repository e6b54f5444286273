"""camera_sim: the camera's stand-in, rendering one frame of the task scene per scene state.

Subscribes  scene (acrl_lfd/SceneState): the object in view and the approach, e.g. from a fixture bag
Publishes   image (sensor_msgs/Image in ~encoding), stamped with the scene state's stamp
Parameters  ~scene (camera scene YAML; default the package's config/camera_scene.yaml),
            ~width, ~height (default the file's 640 x 480), ~encoding (rgb8, bgr8 or mono8), ~seed,
            ~frame_id
"""

from __future__ import annotations

import cv2
import numpy as np
import rospy
from cv_bridge import CvBridge
from sensor_msgs.msg import Image

from acrl_lfd.emulator.camera import CameraScene
from acrl_lfd.msg import SceneState
from bento_common.nodes.run import run_node

_FROM_RGB = {"rgb8": None, "bgr8": cv2.COLOR_RGB2BGR, "mono8": cv2.COLOR_RGB2GRAY}


class CameraSimNode:
    def __init__(self) -> None:
        size = {k: int(rospy.get_param(f"~{k}", 0)) or None for k in ("width", "height")}
        self.scene = CameraScene.from_file(rospy.get_param("~scene", "") or None, **size)
        self.encoding = rospy.get_param("~encoding", "rgb8")
        if self.encoding not in _FROM_RGB:
            raise ValueError(f"~encoding must be one of {', '.join(_FROM_RGB)}, got {self.encoding!r}")
        self.frame_id = rospy.get_param("~frame_id", "camera")
        self.rng = np.random.default_rng(int(rospy.get_param("~seed", 0)))
        self.bridge = CvBridge()
        self.pub = rospy.Publisher("image", Image, queue_size=2)
        rospy.loginfo("camera_sim: %dx%d %s frames of %s", self.scene.width, self.scene.height,
                      self.encoding, ", ".join(self.scene.objects))
        self.sub = rospy.Subscriber("scene", SceneState, self.on_scene, queue_size=2)

    def on_scene(self, msg: SceneState) -> None:
        try:
            rgb = self.scene.render(msg.object, msg.approach, self.rng)
        except KeyError as error:
            rospy.logwarn_throttle(5.0, f"camera_sim: {error}")
            return
        conversion = _FROM_RGB[self.encoding]
        frame = rgb if conversion is None else cv2.cvtColor(rgb, conversion)
        image = self.bridge.cv2_to_imgmsg(frame, encoding=self.encoding)
        image.header.stamp = msg.header.stamp
        image.header.frame_id = self.frame_id
        self.pub.publish(image)


def main() -> None:
    run_node("camera_sim", CameraSimNode, errors=(ValueError,))
