"""The perception node over DDS, fed frames rendered by the sim in the test process: learns the background,
detects a placed object (checked against the sim's segmentation), publishes the debug image, re-learns on
request (from the next frames, or from those stamped after a given time, received already or not), and
reports a learning timeout."""

import time
from itertools import cycle, islice
from pathlib import Path

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from rclpy.qos import QoSProfile, ReliabilityPolicy
from scenes import iou, place_scene, truths
from sensor_msgs.msg import CameraInfo, Image

from cassl_base.image_conversion import from_image_msg, to_image_msg
from cassl_base.workcell import TABLE_HEIGHT
from cassl_msgs.msg import DetectedObjects
from cassl_msgs.srv import LearnBackground
from cassl_sim.world import SimWorld

CONFIG = Path(__file__).resolve().parents[2] / "config" / "perception.yaml"
FRAME = "head_camera_rgb_optical_frame"
LEARN_TIMEOUT = 10.0  # the node's default; 3 s failed twice in 15 passes on 2 cores running two suites at once


class Camera:
    """Publishes sim frames as the head camera driver does."""

    def __init__(self, node, world: SimWorld) -> None:
        qos = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE)
        self.rgb = node.create_publisher(Image, "/head_camera/rgb/image_raw", qos)
        self.depth = node.create_publisher(Image, "/head_camera/depth_registered/image_raw", qos)
        self.info = node.create_publisher(CameraInfo, "/head_camera/rgb/camera_info", qos)
        self.world, self.count = world, 0
        intr = world.intrinsics
        self.camera_info = CameraInfo(width=intr.width, height=intr.height, k=intr.k().flatten().tolist())
        self.camera_info.header.frame_id = FRAME

    def publish(self, frame) -> None:
        self.count += 1
        stamp = Time(sec=self.count)
        self.camera_info.header.stamp = stamp
        self.info.publish(self.camera_info)
        self.rgb.publish(to_image_msg(frame.rgb, "rgb8", FRAME, stamp))
        self.depth.publish(to_image_msg(frame.depth, "32FC1", FRAME, stamp))


@pytest.fixture(scope="module")
def world():
    w = SimWorld(seed=5)
    yield w
    w.close()


def _stream(ros_node, spin_until, camera, frames, until=lambda: False, period=0.15, settle=8.0):
    """Publish frames every `period` s until `until()`; then wait up to `settle` s for it."""
    for frame in frames:
        camera.publish(frame)
        if spin_until(ros_node, until, period):
            return True
    return spin_until(ros_node, until, settle)


def _quiet(ros_node, spin_until, received: list, quiet: float, most: float) -> bool:
    """Spin until nothing has arrived in `received` for `quiet` s (at most `most` s in all)."""
    deadline = time.monotonic() + most
    while time.monotonic() < deadline:
        count = len(received)
        if not spin_until(ros_node, lambda: len(received) > count, quiet):
            return True
    return False


def _until_learned(frames, most: int = 200):
    """`frames` over and over (at most `most`): a learning request is answered from the frames that reach
    perception after it, however late it handles the request or however many frames a loaded machine drops."""
    return islice(cycle(frames), most)


def test_perception_node_detects_relearns_and_draws(world, start_node, ros_node, spin_until):
    process = start_node("perception", params_file=CONFIG, parameters={"learn_timeout": LEARN_TIMEOUT})
    camera = Camera(ros_node, world)
    received: list[DetectedObjects] = []
    debug: list[Image] = []
    ros_node.create_subscription(DetectedObjects, "/perception/objects", received.append, 10)
    ros_node.create_subscription(Image, "/perception/debug_image", debug.append, 2)
    topics = ("/head_camera/rgb/image_raw", "/head_camera/depth_registered/image_raw", "/head_camera/rgb/camera_info")
    assert spin_until(ros_node, lambda: all(ros_node.count_subscribers(t) for t in topics)
                      and ros_node.count_publishers("/perception/objects"), 30), start_node.output(process)
    spin_until(ros_node, lambda: False, 1.0)

    world.clear_objects()
    empty = [world.render(noise=True) for _ in range(8)]
    assert _stream(ros_node, spin_until, camera, empty, lambda: len(received) > 0), start_node.output(process)
    assert all(len(m.objects) == 0 for m in received)

    bodies = place_scene(world, np.random.default_rng(42), 1)
    truth = truths(world, world.render(noise=False, with_segmentation=True), bodies)[0]
    scene = [world.render(noise=True) for _ in range(3)]
    received.clear()
    assert _stream(ros_node, spin_until, camera, scene, lambda: any(m.objects for m in received))
    msg = next(m for m in received if m.objects)
    assert msg.header.frame_id == "base_link" and len(msg.objects) == 1
    obj = msg.objects[0]
    bbox = (obj.bbox.x_offset, obj.bbox.y_offset, obj.bbox.width, obj.bbox.height)
    assert iou(bbox, truth.bbox) >= 0.8
    assert abs(obj.height_pc - truth.top) < 0.015 and abs(obj.table_height - TABLE_HEIGHT) < 0.003
    assert TABLE_HEIGHT < obj.centroid.z < obj.height_pc and 0.45 < obj.centroid.x < 0.85
    assert spin_until(ros_node, lambda: len(debug) > 0, 5)
    image = from_image_msg(debug[-1], "rgb8")
    assert image.shape == (480, 640, 3)

    # re-learn with the object in place: it becomes background
    learn = ros_node.create_client(LearnBackground, "/perception/learn_background")
    assert spin_until(ros_node, learn.service_is_ready, 10)
    spin_until(ros_node, lambda: False, 1.0)
    future = learn.call_async(LearnBackground.Request())
    assert _stream(ros_node, spin_until, camera, _until_learned(scene), future.done)
    assert future.result().success, future.result().message
    received.clear()
    assert _stream(ros_node, spin_until, camera, scene, lambda: len(received) >= 2)
    assert all(len(m.objects) == 0 for m in received)

    # no frames: the service says so after learn_timeout (once perception has gone quiet: a frame still queued
    # when the request came would be learned; waiting for the last frame's answer hangs when a loaded machine
    # drops that frame)
    assert _quiet(ros_node, spin_until, received, 2.0, 15)
    future = learn.call_async(LearnBackground.Request())
    assert spin_until(ros_node, future.done, LEARN_TIMEOUT + 10)
    assert not future.result().success and f"within {LEARN_TIMEOUT} s" in future.result().message
    assert process.poll() is None


def test_learning_after_a_stamp_uses_exactly_the_frames_stamped_after_it(world, start_node, ros_node, spin_until):
    """Frames with an object stamped before `after` are not learned (the object stays foreground); frames
    received before the request but stamped after `after` are learned without waiting for new ones."""
    process = start_node("perception", params_file=CONFIG,
                         parameters={"learn_timeout": LEARN_TIMEOUT, "learn_on_start": False})
    camera = Camera(ros_node, world)
    received: list[DetectedObjects] = []
    ros_node.create_subscription(DetectedObjects, "/perception/objects", received.append, 10)
    learn = ros_node.create_client(LearnBackground, "/perception/learn_background")
    assert spin_until(ros_node, learn.service_is_ready, 30), start_node.output(process)
    spin_until(ros_node, lambda: ros_node.count_subscribers("/head_camera/rgb/image_raw") > 0, 10)
    spin_until(ros_node, lambda: False, 1.0)
    world.clear_objects()
    empty = [world.render(noise=True) for _ in range(5)]
    place_scene(world, np.random.default_rng(7), 1)
    scene = [world.render(noise=True) for _ in range(3)]

    for frame in scene:  # stamped 1..3: before `after`
        camera.publish(frame)
        spin_until(ros_node, lambda: False, 0.15)
    future = learn.call_async(LearnBackground.Request(after=Time(sec=camera.count)))
    assert _stream(ros_node, spin_until, camera, _until_learned(empty), future.done)  # stamped 4 on: learned
    assert future.result().success, future.result().message
    received.clear()
    assert _stream(ros_node, spin_until, camera, scene, lambda: any(m.objects for m in received))

    # the frames stamped after `after` came before the request: learned from what perception kept
    first = camera.count
    for frame in scene * 3:  # 9 frames after `first`, of which 5 are learned: a loaded machine may drop some
        camera.publish(frame)
        spin_until(ros_node, lambda: False, 0.15)
    assert spin_until(ros_node, lambda: received and received[-1].header.stamp.sec == camera.count, 15)
    future = learn.call_async(LearnBackground.Request(after=Time(sec=first)))
    assert spin_until(ros_node, future.done, LEARN_TIMEOUT + 5)  # the answer comes within learn_timeout
    assert future.result().success, future.result().message
    received.clear()
    assert _stream(ros_node, spin_until, camera, scene, lambda: len(received) >= 2)
    assert all(len(m.objects) == 0 for m in received)  # the object is background now
    assert process.poll() is None


def test_a_node_that_never_received_a_frame_exits_to_be_started_again(start_node, ros_node, spin_until):
    """No camera at all: a learning request is left unanswered and the node exits 1 naming the streams (the
    launcher respawns it; a node that has had frames answers a timeout instead, as above)."""
    process = start_node("perception", params_file=CONFIG, parameters={"learn_timeout": 1.0})
    learn = ros_node.create_client(LearnBackground, "/perception/learn_background")
    assert spin_until(ros_node, learn.service_is_ready, 30), start_node.output(process)
    future = learn.call_async(LearnBackground.Request())
    assert spin_until(ros_node, lambda: process.poll() is not None, 15), start_node.output(process)
    assert process.returncode == 1 and not future.done()
    assert "no RGB-D frame since start (publishers: head_camera/rgb/image_raw 0" in start_node.output(process)
