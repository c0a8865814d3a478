"""`perception`: background subtraction on the head camera -> /perception/objects (DetectedObjects).

Subscribes head_camera/rgb/image_raw (rgb8), head_camera/depth_registered/image_raw (32FC1, m, registered
to RGB) and head_camera/rgb/camera_info; pairs RGB and depth by stamp. The first `background_frames`
pairs after start (with `learn_on_start`) or after a call to the service perception/learn_background
(cassl_msgs/LearnBackground) are the empty-table background: the pairs stamped after the request's `after`
(the last few pairs are kept, so pairs that came before the request count too: which frames are learned
does not depend on when the request arrives), or the next ones when `after` is 0; the service answers
once they are learned (or after `learn_timeout` s; a node that has not received one RGB-D pair since it
started then exits 1 instead, naming the streams, so that the launcher starts it again: its subscriptions can
stay deaf over a TCP link while every other node hears the camera). From then on every pair gives one DetectedObjects
(header: the RGB stamp, frame base_link; bboxes in image pixels) and, with `publish_debug`,
perception/debug_image (rgb8, the detections drawn). The camera pose in base_link comes from the robot
model unless `camera_position` [x, y, z] and `camera_orientation` [x, y, z, w] (optical frame) are given
(a real robot's calibration). The camera subscriptions keep `frame_queue` frames a stream: a frame dropped
while this node is starved of CPU would change which frames it learns or which one a trial's detection comes
from (each has its own noise).
"""

from __future__ import annotations

import threading
from collections import deque

import numpy as np
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image

from cassl.perception.background import ForegroundConfig
from cassl.perception.detection import DetectionConfig
from cassl.perception.messages import detected_objects
from cassl.perception.pipeline import Perception, draw
from cassl_base.camera import Camera
from cassl_base.description import camera_pose
from cassl_base.errors import ConfigError, NodeFinished
from cassl_base.image_conversion import depth_metres, from_image_msg, to_image_msg
from cassl_base.transforms import quaternion_matrix
from cassl_msgs.msg import DetectedObjects
from cassl_msgs.srv import LearnBackground

PENDING_FRAMES = 10  # unmatched RGB or depth images kept while waiting for their partner
RECENT_EXTRA = 3  # pairs kept beyond background_frames, for a learn request's `after`


def _stamp_key(msg) -> tuple[int, int]:
    return msg.header.stamp.sec, msg.header.stamp.nanosec


class PerceptionNode(Node):
    """Detects objects placed on the table after the background was learned."""

    def __init__(self, **kwargs) -> None:
        super().__init__("perception", **kwargs)
        p = self.declare_parameter
        frames = int(p("background_frames", 5).value)
        learn_on_start = bool(p("learn_on_start", True).value)
        self.learn_timeout = float(p("learn_timeout", 10.0).value)
        self.publish_debug = bool(p("publish_debug", True).value)
        frame_queue = int(p("frame_queue", 30).value)
        position = [float(v) for v in p("camera_position", [0.0]).value]
        orientation = [float(v) for v in p("camera_orientation", [0.0]).value]
        defaults_fg, defaults_det = ForegroundConfig(), DetectionConfig()
        fg = ForegroundConfig(**{k: type(v)(p(k, v).value) for k, v in vars(defaults_fg).items()})
        det = DetectionConfig(**{k: type(v)(p(k, v).value) for k, v in vars(defaults_det).items()})
        error = fg.check() or det.check()
        if frames < 1 or self.learn_timeout <= 0 or frame_queue < 1:
            error = error or "background_frames >= 1, learn_timeout > 0 and frame_queue >= 1"
        if error:
            raise ConfigError(f"perception: {error}")
        if len(position) == 3 and len(orientation) == 4:
            if not np.isclose(np.linalg.norm(orientation), 1.0, atol=1e-3):
                raise ConfigError("camera_orientation must be a unit quaternion [x, y, z, w]")
            self.camera_position, self.camera_rotation = np.array(position), quaternion_matrix(orientation)
        elif len(position) == 1 and len(orientation) == 1:
            self.camera_position, self.camera_rotation = camera_pose()
        else:
            raise ConfigError("give both camera_position [x, y, z] and camera_orientation [x, y, z, w], or neither")
        self.frames, self.fg, self.det = frames, fg, det
        self.perception: Perception | None = None  # built once camera_info arrives
        self.learning = learn_on_start
        self.learn_after: tuple[int, int] = (0, 0)  # frames stamped at or before this are not learned
        self.recent: deque = deque(maxlen=frames + RECENT_EXTRA)  # (stamp, rgb, depth) of the last frames
        self.learned = threading.Event()
        self.lock = threading.Lock()
        self.rgb: dict[tuple[int, int], Image] = {}
        self.depth: dict[tuple[int, int], Image] = {}
        self.pairs = 0  # RGB-D pairs received since start
        qos = QoSProfile(depth=frame_queue, reliability=ReliabilityPolicy.RELIABLE)
        frames_group = MutuallyExclusiveCallbackGroup()
        self.create_subscription(Image, "head_camera/rgb/image_raw", self._on_rgb, qos, callback_group=frames_group)
        self.create_subscription(Image, "head_camera/depth_registered/image_raw", self._on_depth, qos,
                                 callback_group=frames_group)
        self.create_subscription(CameraInfo, "head_camera/rgb/camera_info", self._on_info, qos,
                                 callback_group=frames_group)
        self.objects_pub = self.create_publisher(DetectedObjects, "perception/objects", 10)
        self.debug_pub = self.create_publisher(Image, "perception/debug_image", 2)
        self.create_service(LearnBackground, "perception/learn_background", self._learn_service,
                            callback_group=ReentrantCallbackGroup())

    # ---- inputs -------------------------------------------------------------------------------------------
    def _on_info(self, msg: CameraInfo) -> None:
        if self.perception is not None:
            return
        fx, fy, cx, cy = msg.k[0], msg.k[4], msg.k[2], msg.k[5]
        if fx <= 0 or fy <= 0:
            self.get_logger().error("camera_info without a focal length; waiting for a valid one")
            return
        camera = Camera(fx, fy, cx, cy, self.camera_position, self.camera_rotation)
        with self.lock:
            self.perception = Perception(camera, self.frames, self.fg, self.det)
            self._learn_recent()  # the frames that came before the camera's calibration

    def _on_rgb(self, msg: Image) -> None:
        self._pair(msg, self.rgb, self.depth, rgb_first=True)

    def _on_depth(self, msg: Image) -> None:
        self._pair(msg, self.depth, self.rgb, rgb_first=False)

    def _pair(self, msg: Image, mine: dict, other: dict, rgb_first: bool) -> None:
        key = _stamp_key(msg)
        partner = other.pop(key, None)
        if partner is None:
            mine[key] = msg
            while len(mine) > PENDING_FRAMES:
                mine.pop(next(iter(mine)))
            return
        for old in [k for k in other if k < key]:  # older halves will never be matched now
            other.pop(old)
        rgb_msg, depth_msg = (msg, partner) if rgb_first else (partner, msg)
        self.pairs += 1
        try:
            rgb = from_image_msg(rgb_msg, "rgb8")
            depth = depth_metres(depth_msg)
            if rgb.shape[:2] != depth.shape:
                raise ValueError(f"rgb {rgb.shape[:2]} and depth {depth.shape} differ in size")
            self._frame(rgb, depth, rgb_msg)
        except ValueError as exc:
            self.get_logger().error(f"frame dropped: {exc}", throttle_duration_sec=5.0)

    # ---- processing ---------------------------------------------------------------------------------------
    def _frame(self, rgb: np.ndarray, depth: np.ndarray, rgb_msg: Image) -> None:
        with self.lock:
            stamp = _stamp_key(rgb_msg)
            if self.recent and stamp < self.recent[-1][0]:  # the camera's clock went back: a restarted sim
                self.recent.clear()
                if self.learn_after > stamp:
                    self.learn_after = (0, 0)
            self.recent.append((stamp, rgb, depth))
            perception = self.perception
            if perception is None:
                return
            if self.learning:
                self._learn_recent()
                return
            if not perception.ready:
                return
            detections = perception.process(rgb, depth)
        self.objects_pub.publish(detected_objects(detections, rgb_msg.header.stamp))
        if self.publish_debug:
            self.debug_pub.publish(to_image_msg(draw(rgb, detections), "rgb8", rgb_msg.header.frame_id,
                                                rgb_msg.header.stamp))

    def _learn_recent(self) -> None:
        """While learning, the kept frames stamped after `learn_after` go into the background in order
        (`learn_after` follows them, so none counts twice); the last one needed ends the learning. Under
        the lock, with the perception built."""
        for stamp, rgb, depth in list(self.recent):
            if not self.learning:
                return
            if stamp > self.learn_after:
                self.learn_after = stamp
                if self.perception.learn(rgb, depth):
                    self.learning = False
                    self.learned.set()
                    table = self.perception.table
                    self.get_logger().info("background learned" + (
                        f", table at z = {table.c:.3f} m" if table is not None else ", no table plane found"))

    def _learn_service(self, request, response):
        with self.lock:
            self.learned.clear()
            after = (request.after.sec, request.after.nanosec)
            if after == (0, 0):  # the next frames: none of those kept
                after = max((stamp for stamp, _, _ in self.recent), default=(0, 0))
            self.learn_after, self.learning = after, True
            if self.perception is not None:
                self.perception.relearn()
                self._learn_recent()  # frames that came before the request but after `after` count
        if self.learned.wait(self.learn_timeout):
            response.success, response.message = True, f"background learned from {self.frames} frames"
        elif self.pairs == 0:
            topics = ("head_camera/rgb/image_raw", "head_camera/depth_registered/image_raw",
                      "head_camera/rgb/camera_info")
            publishers = ", ".join(f"{t} {self.count_publishers(t)}" for t in topics)
            self.get_logger().error(f"no RGB-D frame since start (publishers: {publishers}), none within "
                                    f"{self.learn_timeout} s of a learning request: exiting to be started again")
            self.create_timer(0.05, self._exit_deaf)  # the executor raises a callback's exception only once
            raise NodeFinished(1)                      # another callback is ready: this one, unanswered
        else:
            response.success = False
            response.message = f"no {self.frames} RGB-D frames (with camera_info) within {self.learn_timeout} s"
        return response

    def _exit_deaf(self) -> None:
        raise NodeFinished(1)
