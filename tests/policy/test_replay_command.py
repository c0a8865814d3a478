"""`cassl replay` publishes a bag's camera frames, byte for byte, with the recorded timing scaled by --rate."""
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from policy_helpers import BOX, SCENE
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String

from cassl.bag.writer import BagWriter
from cassl.cli import main
from cassl.launch.launcher import die_with_parent
from cassl_base.image_conversion import from_image_msg, to_image_msg
from cassl_msgs.srv import GetGraspPolicy

RGB, INFO = "/head_camera/rgb/image_raw", "/head_camera/rgb/camera_info"
FRAMES, PERIOD_NS = 5, 200_000_000  # 0.8 s from first to last frame


def frame(i: int) -> np.ndarray:
    return np.random.default_rng(i).integers(0, 255, (48, 64, 3), dtype=np.uint8)


def write_camera_bag(path) -> None:
    writer = BagWriter(path)
    for topic, msgtype in ((RGB, "sensor_msgs/msg/Image"), (INFO, "sensor_msgs/msg/CameraInfo"),
                           ("/chatter", "std_msgs/msg/String")):
        writer.add_topic(topic, msgtype)
    for i in range(FRAMES):
        image = to_image_msg(frame(i), "rgb8", "head_camera_rgb_optical_frame")
        image.header.stamp.sec = 100 + i
        writer.write(RGB, 10**9 + i * PERIOD_NS, serialize_message(image))
        writer.write(INFO, 10**9 + i * PERIOD_NS + 1, serialize_message(CameraInfo(width=64, height=48)))
        writer.write("/chatter", 10**9 + i * PERIOD_NS + 2, serialize_message(String(data=f"x{i}")))
    writer.close()


def subscribe(node):
    got = {RGB: [], INFO: [], "/chatter": []}
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    for topic, cls in ((RGB, Image), (INFO, CameraInfo), ("/chatter", String)):
        node.create_subscription(cls, topic, lambda m, t=topic: got[t].append((time.monotonic(), m)), qos)
    return got


STARTED: list[subprocess.Popen] = []


@pytest.fixture(autouse=True)
def no_replay_left():
    """A replay a failed test left running would publish into the next test's domain: kill it."""
    yield
    while STARTED:
        process = STARTED.pop()
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(10)


def replay(tmp_path, ros_env, *args):
    process = subprocess.Popen([sys.executable, "-m", "cassl.cli", "replay", str(tmp_path / "bag"), "--wait-for",
                                "1", *args], env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True, preexec_fn=die_with_parent)
    STARTED.append(process)
    return process


def test_replay_publishes_the_camera_frames_in_time(tmp_path, ros_env, ros_node, spin_until):
    write_camera_bag(tmp_path / "bag")
    got = subscribe(ros_node)
    process = replay(tmp_path, ros_env, "--rate", "2")
    assert spin_until(ros_node, lambda: len(got[RGB]) == FRAMES and len(got[INFO]) == FRAMES, 30), \
        process.communicate(timeout=10)[0]
    assert process.wait(15) == 0
    out = process.stdout.read()
    assert f"published {2 * FRAMES} messages on 2 topics" in out
    for i, (_, msg) in enumerate(got[RGB]):
        assert msg.header.stamp.sec == 100 + i and msg.header.frame_id == "head_camera_rgb_optical_frame"
        assert np.array_equal(from_image_msg(msg, "rgb8"), frame(i))
    assert all(m.width == 64 and m.height == 48 for _, m in got[INFO])
    assert got["/chatter"] == []  # not a camera topic
    # the replayer's own clock from the first publish to the last (receive times bunch up on a loaded machine):
    # 0.8 s recorded at rate 2 is 0.4 s, never less; more only when the machine is slow
    span = float(re.search(r"over ([0-9.]+) s", out).group(1))
    assert 0.39 <= span < 5.0, span


def test_replay_loops_and_picks_topics(tmp_path, ros_env, ros_node, spin_until):
    write_camera_bag(tmp_path / "bag")
    got = subscribe(ros_node)
    process = replay(tmp_path, ros_env, "--rate", "10", "--loop", "--topics", RGB, "/chatter")
    assert spin_until(ros_node, lambda: len(got["/chatter"]) >= 2 * FRAMES, 30), process.communicate(timeout=10)[0]
    os.killpg(process.pid, signal.SIGINT)
    assert process.wait(15) == 130
    assert [m.data for _, m in got["/chatter"][:2 * FRAMES]] == [f"x{i % FRAMES}" for i in range(2 * FRAMES)]
    assert len(got[RGB]) >= 2 * FRAMES and got[INFO] == []


def test_bad_replays(tmp_path, capsys):
    write_camera_bag(tmp_path / "bag")
    unclosed = BagWriter(tmp_path / "unclosed")
    unclosed.add_topic(RGB, "sensor_msgs/msg/Image")
    unclosed.write(RGB, 1, serialize_message(to_image_msg(frame(0), "rgb8")))
    unclosed.flush()
    cases = [
        ([str(tmp_path / "none")], "no such bag"),
        ([str(tmp_path / "unclosed")], "was not closed (its recorder was killed): run `cassl bag recover"),
        ([str(tmp_path / "bag"), "--topics", "/nope"], "topics not in the bag: /nope; its topics: "),
        ([str(tmp_path / "bag"), "--rate", "0"], "--rate must be positive"),
    ]
    for args, message in cases:
        assert main(["replay", *args]) == 2
        assert message in capsys.readouterr().err


def test_replayed_frames_feed_the_policy_server(tmp_path, checkpoints, ros_env, start_node, ros_node, spin_until):
    """No sim: camera frames from a bag, a detection box given by the test, controls from the policy server."""
    writer = BagWriter(tmp_path / "bag")
    writer.add_topic(RGB, "sensor_msgs/msg/Image")
    for i in range(3):
        writer.write(RGB, 10**9 + i * PERIOD_NS, serialize_message(to_image_msg(SCENE, "rgb8")))
    writer.close()
    server = start_node("policy_server", parameters={"checkpoint": str(checkpoints[0]), "n_patches": 20})
    client = ros_node.create_client(GetGraspPolicy, "/policy/get_grasp")
    assert spin_until(ros_node, lambda: client.service_is_ready() or server.poll() is not None, 30)
    spin_until(ros_node, lambda: False, 1.0)  # let the response path match too (see test_policy_server_node)
    got = subscribe(ros_node)
    process = replay(tmp_path, ros_env)
    assert spin_until(ros_node, lambda: len(got[RGB]) == 3, 30), process.communicate(timeout=10)[0]
    request = GetGraspPolicy.Request(mode=GetGraspPolicy.Request.MODE_GREEDY, image=got[RGB][-1][1], seed=1)
    request.object.bbox.x_offset, request.object.bbox.y_offset, request.object.bbox.width, \
        request.object.bbox.height = BOX
    answer = spin_until.call(ros_node, client, request, 20)  # greedy and seeded: idempotent
    assert answer.success, answer.message
    assert len(answer.probabilities) == 68 and answer.model_id.startswith("stage0.pt@stage0:")
    assert process.wait(15) == 0
