"""What the orchestrator keeps of the robot's streams: recent camera frames by stamp, the robot's clock, the
arm's joint state, the hand's latest status and the latest detections, each waited on from the worker thread.

The clock is the newest stamp of the joint states and camera frames (no /clock subscription: at 100 Hz it
would cost the orchestrator more than everything else it receives). What a motion did is read from messages
*published* after its result came (their DDS source timestamp, wall time): under load a backlog of messages
sent during the motion can still be arriving after the result, newer than the clock the orchestrator has
seen, so neither a stamp after that clock nor a count of messages received after the result tells them
apart. This needs the robot's and the orchestrator's clocks in step (one machine, or NTP)."""

from __future__ import annotations

import threading
from collections import OrderedDict

from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState

from cassl_base.ros_time import to_seconds
from cassl_msgs.msg import DetectedObjects
from robotiq_3f_interfaces.msg import Status

KEPT_FRAMES = 12  # RGB and depth images kept per stream, by stamp
CLOCK_BACK = 5.0  # s: a frame or joint state this much older than the clock comes from a restarted sim
FRAME_QUEUE = 30  # camera images queued a stream: one dropped under load would change a trial's detection


def stamp_of(msg) -> float:
    """A header's time in seconds."""
    return to_seconds(msg.header.stamp)


def published_ns(info: dict) -> int:
    """When a message was published (wall time, ns), from the MessageInfo rclpy hands a callback."""
    return info["source_timestamp"]


class Sensors:
    """Thread-safe latest values of the subscribed streams; subscription callbacks feed it."""

    def __init__(self) -> None:
        self._changed = threading.Condition()
        self.rgb: OrderedDict[float, Image] = OrderedDict()
        self.depth: OrderedDict[float, Image] = OrderedDict()
        self.info: CameraInfo | None = None
        self.clock = 0.0
        self.depth_published: OrderedDict[float, int] = OrderedDict()  # a depth image's stamp -> published_ns
        self.joints: JointState | None = None
        self.joints_published = 0  # ns
        self.hand_status: Status | None = None
        self.hand_status_published = 0  # ns
        self.detections: OrderedDict[float, DetectedObjects] = OrderedDict()  # by stamp, the latest KEPT_FRAMES

    def subscribe(self, node: Node, namespace: str, group: CallbackGroup) -> None:
        """Feed this from one robot's streams (under `namespace`)."""
        images = QoSProfile(depth=FRAME_QUEUE, reliability=ReliabilityPolicy.RELIABLE)
        ns = namespace
        node.create_subscription(Image, f"{ns}/head_camera/rgb/image_raw", self.on_rgb, images, callback_group=group)
        node.create_subscription(Image, f"{ns}/head_camera/depth_registered/image_raw", self.on_depth, images,
                                 callback_group=group)  # two-argument callbacks get rclpy's MessageInfo
        node.create_subscription(CameraInfo, f"{ns}/head_camera/rgb/camera_info", self.on_info, images,
                                 callback_group=group)
        node.create_subscription(JointState, f"{ns}/joint_states", self.on_joints, 10, callback_group=group)
        node.create_subscription(Status, f"{ns}/gripper/status", self.on_hand_status, 10, callback_group=group)
        node.create_subscription(DetectedObjects, f"{ns}/perception/objects", self.on_detections, 10,
                                 callback_group=group)

    def forget(self) -> None:
        """Drop the frames, clock, joint state and detections (a respawned sim's clock starts again)."""
        with self._changed:
            self._forget()

    def _forget(self) -> None:
        self.rgb.clear()
        self.depth.clear()
        self.depth_published.clear()
        self.detections.clear()
        self.clock, self.joints, self.joints_published = 0.0, None, 0

    def _clock_went_back(self, stamp: float) -> None:
        """Under the lock: a stamp CLOCK_BACK older than the clock means the sim restarted and what is kept is
        of the old one (even after forget(): the old sim's last messages can still be in flight)."""
        if stamp < self.clock - CLOCK_BACK:
            self._forget()

    def _keep(self, frames: OrderedDict, msg: Image) -> float:
        """Under the lock: keep a frame by its stamp (the latest KEPT_FRAMES); returns the stamp."""
        stamp = stamp_of(msg)
        self._clock_went_back(stamp)
        frames[stamp] = msg
        self.clock = max(self.clock, stamp)
        while len(frames) > KEPT_FRAMES:
            frames.popitem(last=False)
        self._changed.notify_all()
        return stamp

    def on_rgb(self, msg: Image) -> None:
        with self._changed:
            self._keep(self.rgb, msg)

    def on_depth(self, msg: Image, info: dict) -> None:
        with self._changed:
            self.depth_published[self._keep(self.depth, msg)] = published_ns(info)
            for stamp in [s for s in self.depth_published if s not in self.depth]:
                del self.depth_published[stamp]

    def on_info(self, msg: CameraInfo) -> None:
        self.info = msg

    def on_joints(self, msg: JointState, info: dict) -> None:
        with self._changed:
            self._clock_went_back(stamp_of(msg))
            self.joints, self.joints_published = msg, published_ns(info)
            self.clock = max(self.clock, stamp_of(msg))
            self._changed.notify_all()

    def on_hand_status(self, msg: Status, info: dict) -> None:
        with self._changed:
            self.hand_status, self.hand_status_published = msg, published_ns(info)
            self._changed.notify_all()

    def on_detections(self, msg: DetectedObjects) -> None:
        with self._changed:
            self.detections[stamp_of(msg)] = msg
            while len(self.detections) > KEPT_FRAMES:
                self.detections.popitem(last=False)
            self._changed.notify_all()

    def wait(self, condition, timeout: float):
        """condition()'s first truthy value within `timeout` seconds, else None."""
        with self._changed:
            return self._changed.wait_for(condition, timeout) or None

    def joints_after(self, t: float, timeout: float) -> JointState | None:
        """The latest joint state, once one stamped after sim time t has come."""
        return self.wait(lambda: self.joints if self.joints is not None and stamp_of(self.joints) > t else None,
                         timeout)

    def joints_published_after(self, wall_ns: int, timeout: float) -> JointState | None:
        """The latest joint state, once one published after wall time `wall_ns` has come."""
        return self.wait(lambda: self.joints if self.joints_published > wall_ns else None, timeout)

    def perception_current(self) -> bool:
        """Whether a detection (of any objects) is stamped within the clock: perception has processed a frame of
        the camera as it is now, not only the frames of a sim that restarted since."""
        with self._changed:
            return any(0.0 < stamp <= self.clock for stamp in self.detections)

    def hand_status_published_after(self, wall_ns: int, timeout: float) -> Status | None:
        """The hand's latest status, once one published after wall time `wall_ns` has come."""
        return self.wait(lambda: self.hand_status if self.hand_status_published > wall_ns else None, timeout)

    def depth_published_after(self, wall_ns: int, timeout: float) -> Image | None:
        """The first depth image published after wall time `wall_ns`."""
        return self.wait(lambda: next((self.depth[s] for s, p in self.depth_published.items() if p > wall_ns),
                                      None), timeout)

    def detection_after(self, t: float, timeout: float) -> tuple[DetectedObjects, Image, Image] | None:
        """The first detections (one object or more) stamped after sim time t, with their RGB and depth images:
        the earliest such frame, however late the worker looks (later frames carry other camera noise)."""
        def ready():
            for s, d in sorted(self.detections.items()):
                if s > t and d.objects and s in self.rgb and s in self.depth:
                    return d, self.rgb[s], self.depth[s]
            return None
        return self.wait(ready, timeout)
