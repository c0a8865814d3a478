"""The sim's head camera: RGB, registered depth and camera_info of the shared world's PrimeSense-like camera,
rendered on the simulation thread by the camera driver (drivers/head_camera.py)."""

from __future__ import annotations

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image

from cassl_base import description as rd
from cassl_base.image_conversion import camera_info_msg, to_image_msg
from cassl_base.ros_time import time_msg
from cassl_sim.drivers.head_camera import CameraDriver
from cassl_sim.handlers.shared_world import SharedWorld

CAMERA_QUEUE = 30  # frames a camera publisher keeps for a reliable reader that fell behind (2 s at 15 Hz)


class HeadCamera:
    """head_camera/rgb/image_raw, head_camera/depth_registered/image_raw and head_camera/rgb/camera_info."""

    def __init__(self, node: Node, shared: SharedWorld, depth_noise: bool) -> None:
        self.shared, self.driver = shared, CameraDriver(shared, depth_noise)
        qos = QoSProfile(depth=CAMERA_QUEUE, reliability=ReliabilityPolicy.RELIABLE)
        self.rgb_pub = node.create_publisher(Image, "head_camera/rgb/image_raw", qos)
        self.depth_pub = node.create_publisher(Image, "head_camera/depth_registered/image_raw", qos)
        self.info_pub = node.create_publisher(CameraInfo, "head_camera/rgb/camera_info", qos)

    def render(self):
        """The next frame (on the simulation thread, under the lock)."""
        return self.driver.render()

    def publish(self, frame, now: float) -> None:
        stamp = time_msg(now)
        self.rgb_pub.publish(to_image_msg(frame.rgb, "rgb8", rd.CAMERA_FRAME, stamp))
        self.depth_pub.publish(to_image_msg(frame.depth, "32FC1", rd.CAMERA_FRAME, stamp))
        intr = self.driver.intrinsics
        self.info_pub.publish(camera_info_msg(intr.k(), intr.width, intr.height, rd.CAMERA_FRAME, stamp))
