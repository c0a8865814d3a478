"""No sim node: a bag of camera frames rendered by the simulator, replayed with `cassl replay` into perception
and the policy server, gives a detection where the object is and grasp controls for it."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy")

from builtin_interfaces.msg import Time  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import CameraInfo, Image  # noqa: E402

from cassl.bag.writer import BagWriter  # noqa: E402
from cassl.launch.launcher import die_with_parent  # noqa: E402
from cassl_base.description import CAMERA_FRAME  # noqa: E402
from cassl_base.image_conversion import camera_info_msg, from_image_msg, to_image_msg  # noqa: E402
from cassl_learner.controls import BINS, CONTROLS  # noqa: E402
from cassl_msgs.msg import DetectedObjects  # noqa: E402
from cassl_msgs.srv import GetGraspPolicy  # noqa: E402
from cassl_sim import objects  # noqa: E402
from cassl_sim.world import SimWorld  # noqa: E402

CONFIG = Path(__file__).resolve().parents[2] / "config"
RGB, DEPTH, INFO = ("/head_camera/rgb/image_raw", "/head_camera/depth_registered/image_raw",
                    "/head_camera/rgb/camera_info")
EMPTY, WITH_OBJECT = 8, 4  # perception learns from the first 5 pairs it gets (3 may be lost before it is set up)
PERIOD_NS = 250_000_000  # 4 Hz: perception (a 5-deep queue) keeps up on a loaded machine
FIRST_SEC = 100  # frame i is stamped FIRST_SEC + i s


def stamp_key(msg) -> tuple[int, int]:
    return msg.header.stamp.sec, msg.header.stamp.nanosec


def write_sim_bag(path: Path) -> dict:
    """Empty-table frames, then frames with rand_010 on the table, as the sim's camera publishes them.

    Returns the ground truth of the object: its segmentation bbox (x, y, w, h) and its projected centre (u, v).
    """
    world = SimWorld(seed=11, use_egl=False)
    try:
        intr = world.intrinsics
        writer = BagWriter(path)
        for topic, msgtype in ((INFO, "sensor_msgs/msg/CameraInfo"), (RGB, "sensor_msgs/msg/Image"),
                               (DEPTH, "sensor_msgs/msg/Image")):
            writer.add_topic(topic, msgtype)
        truth = None
        for i in range(EMPTY + WITH_OBJECT):
            if i == EMPTY:
                placed = world.place(objects.get("rand_010"), x=0.63, y=0.02, yaw=0.4, random_tilt=False)
                clean = world.render(noise=False, with_segmentation=True)
                mask = (clean.seg >= 0) & ((clean.seg & ((1 << 24) - 1)) == placed.body)
                vs, us = np.nonzero(mask)
                assert len(us) > 500, "the object is not in view"
                lo, hi = world.object_bounds(placed)
                position, rotation = world.camera_pose()
                u, v = intr.project(rotation.T @ ((lo + hi) / 2 - position))
                truth = {"bbox": (int(us.min()), int(vs.min()), int(us.max() - us.min() + 1),
                                  int(vs.max() - vs.min() + 1)), "centre": (float(u), float(v))}
            frame = world.render(noise=True)
            stamp = Time(sec=FIRST_SEC + i)
            t = 10**9 + i * PERIOD_NS
            writer.write(INFO, t, serialize_message(camera_info_msg(intr.k(), intr.width, intr.height,
                                                                    CAMERA_FRAME, stamp)))
            writer.write(RGB, t + 1, serialize_message(to_image_msg(frame.rgb, "rgb8", CAMERA_FRAME, stamp)))
            writer.write(DEPTH, t + 2, serialize_message(to_image_msg(frame.depth, "32FC1", CAMERA_FRAME, stamp)))
        writer.close()
        return truth
    finally:
        world.close()


def iou(a, b) -> float:
    w = max(0, min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0]))
    h = max(0, min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1]))
    inter = w * h
    return inter / float(a[2] * a[3] + b[2] * b[3] - inter) if inter else 0.0


def test_replayed_sim_frames_feed_perception_and_the_policy_server(tmp_path, checkpoints, ros_env, start_node,
                                                                   ros_node, spin_until):
    truth = write_sim_bag(tmp_path / "bag")
    perception = start_node("perception", params_file=CONFIG / "perception.yaml", parameters={"learn_on_start": True})
    server = start_node("policy_server", params_file=CONFIG / "policy_server.yaml",
                        parameters={"checkpoint": str(checkpoints[0])})
    logs = lambda: "\n".join(start_node.output(p) for p in (perception, server))  # noqa: E731

    qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    detections: list[DetectedObjects] = []
    frames: dict[str, dict] = {RGB: {}, DEPTH: {}, INFO: {}}
    seen = ros_node.create_subscription(DetectedObjects, "/perception/objects", detections.append, qos)
    for topic, cls in ((RGB, Image), (DEPTH, Image), (INFO, CameraInfo)):
        ros_node.create_subscription(cls, topic, lambda m, t=topic: frames[t].setdefault(stamp_key(m), m), qos)
    client = ros_node.create_client(GetGraspPolicy, "/policy/get_grasp")
    ready = lambda: (all(ros_node.count_subscribers(t) >= 2 for t in frames)  # noqa: E731
                     and seen.get_publisher_count() >= 1 and client.service_is_ready())  # matched, not only seen
    assert spin_until(ros_node, lambda: ready() or perception.poll() is not None or server.poll() is not None,
                      60) and ready(), logs()
    spin_until(ros_node, lambda: False, 1.0)  # let the service's response path match too

    # --wait-for 2: perception's and this test's subscriptions on every camera topic
    replay = subprocess.Popen([sys.executable, "-m", "cassl.cli", "replay", str(tmp_path / "bag"), "--wait-for", "2"],
                              env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              start_new_session=True, preexec_fn=die_with_parent)
    try:
        first_object = (FIRST_SEC + EMPTY, 0)
        found = lambda: next((d for d in detections if stamp_key(d) >= first_object and len(d.objects) == 1  # noqa
                              and stamp_key(d) in frames[RGB]), None)
        assert spin_until(ros_node, lambda: found() is not None or replay.poll() not in (None, 0), 30), \
            f"detections {[(stamp_key(d), len(d.objects)) for d in detections]}\n{logs()}"
        out, _ = replay.communicate(timeout=15)
    finally:
        if replay.poll() is None:
            replay.kill()
            replay.wait()
    assert replay.returncode == 0, out
    total = EMPTY + WITH_OBJECT
    assert f"published {3 * total} messages on 3 topics" in out
    assert spin_until(ros_node, lambda: all(len(frames[t]) == total for t in frames), 10), \
        {t: len(f) for t, f in frames.items()}

    # the empty table: no detections; the object frames: one object, where the sim put it
    assert all(not d.objects for d in detections if stamp_key(d) < first_object), \
        [(stamp_key(d), len(d.objects)) for d in detections]
    detection = found()
    assert detection.header.frame_id == "base_link"
    obj = detection.objects[0]
    box = (obj.bbox.x_offset, obj.bbox.y_offset, obj.bbox.width, obj.bbox.height)
    assert iou(box, truth["bbox"]) >= 0.7, (box, truth)
    u, v = truth["centre"]
    assert box[0] <= u < box[0] + box[2] and box[1] <= v < box[1] + box[3], (box, truth)
    assert 0.55 < obj.centroid.x < 0.72 and -0.06 < obj.centroid.y < 0.10 and obj.height_pc > obj.table_height

    # the policy, as the orchestrator asks it: the replayed image of the detection's stamp and the detection
    image = frames[RGB][stamp_key(detection)]
    assert from_image_msg(image, "rgb8").shape == (480, 640, 3)
    request = GetGraspPolicy.Request(image=image, object=obj, mode=GetGraspPolicy.Request.MODE_GREEDY, seed=7)
    answer = spin_until.call(ros_node, client, request, 20)  # greedy and seeded: idempotent
    assert answer.success, answer.message
    c = answer.controls
    values = (c.theta, c.alpha, c.beta, c.height, c.mode, c.force)
    for control, value in zip(CONTROLS, values):
        control.check(float(value))  # inside Table I's range (ValueError otherwise)
    assert box[0] <= answer.patch_x < box[0] + box[2] and box[1] <= answer.patch_y < box[1] + box[3]
    probs = np.array(answer.probabilities)
    assert len(probs) == sum(BINS) and np.all((probs >= 0) & (probs <= 1)), probs
    assert answer.model_id.startswith("stage0.pt@stage0:")
    assert perception.poll() is None and server.poll() is None
