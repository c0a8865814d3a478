"""A camera driver stand-in that publishes deterministic RGB-D test frames at a fixed rate.

Publishes rgb/image_raw (rgb8), depth_registered/image_raw (32FC1) and rgb/camera_info under the
head_camera namespace, like the Fetch's head camera. Frame i carries the stamp i / rate (synthetic time),
so a recording can be checked frame by frame with pattern_frame(i).
"""

from __future__ import annotations

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image

from cassl.demo.pattern import camera_matrix, pattern_frame
from cassl_base.errors import ConfigError, NodeFinished
from cassl_base.image_conversion import camera_info_msg, to_image_msg
from cassl_base.ros_time import time_msg

ACK_TIMEOUT = 10.0  # s a finished camera waits for its last frames to be delivered


class PatternCamera(Node):
    """Publishes `count` frames at `rate` Hz, once `wait_for_subscribers` subscribers listen to the
    RGB image, then exits once its subscribers have acknowledged every frame (at most ACK_TIMEOUT s).

    count 0 publishes until stopped.
    """

    def __init__(self, **kwargs) -> None:
        super().__init__("pattern_camera", **kwargs)
        self.rate = float(self.declare_parameter("rate", 30.0).value)
        self.count = int(self.declare_parameter("count", 0).value)
        self.frame_id = str(self.declare_parameter("frame_id", "head_camera_rgb_optical_frame").value)
        self.width = int(self.declare_parameter("width", 640).value)
        self.height = int(self.declare_parameter("height", 480).value)
        self.wait_for = int(self.declare_parameter("wait_for_subscribers", 0).value)
        if not 0 < self.rate <= 1000 or self.count < 0 or self.width <= 0 or self.height <= 0:
            raise ConfigError("rate must be in (0, 1000] Hz, count >= 0, width and height > 0")
        depth = int(self.declare_parameter("qos_depth", 30).value)
        qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        self.rgb_pub = self.create_publisher(Image, "head_camera/rgb/image_raw", qos)
        self.depth_pub = self.create_publisher(Image, "head_camera/depth_registered/image_raw", qos)
        self.info_pub = self.create_publisher(CameraInfo, "head_camera/rgb/camera_info", qos)
        self.index = 0
        self.timer = self.create_timer(1.0 / self.rate, self.publish_frame)

    def publish_frame(self) -> None:
        """Publish the next frame, or stop the timer once `count` frames are out."""
        if self.count and self.index >= self.count:
            for publisher in (self.rgb_pub, self.depth_pub, self.info_pub):  # exiting drops what is undelivered
                publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT))
            raise NodeFinished(0)
        if self.index == 0 and self.rgb_pub.get_subscription_count() < self.wait_for:
            return
        stamp = time_msg(self.index / self.rate)
        rgb, depth = pattern_frame(self.index, self.width, self.height)
        self.rgb_pub.publish(to_image_msg(rgb, "rgb8", self.frame_id, stamp))
        self.depth_pub.publish(to_image_msg(depth, "32FC1", self.frame_id, stamp))
        self.info_pub.publish(camera_info_msg(camera_matrix(self.width, self.height), self.width, self.height,
                                              self.frame_id, stamp))
        self.index += 1
