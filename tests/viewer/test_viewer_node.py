"""The viewer node serves the graph's topics over Foxglove's WebSocket protocol: a client (the `websockets`
library, speaking the protocol by hand) subscribes and receives a trial record, a camera image and a latched
topic published before it connected, each decodable with its advertised ROS 2 schema."""

import argparse
import json
import re
import struct
import time

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image
from websockets.sync.client import connect

from cassl.bag.typestore import cassl_typestore
from cassl_base.image_conversion import to_image_msg
from cassl_msgs.msg import GraspTrial
from tf2_msgs.msg import TFMessage

TOPICS = {"/cassl/trials": "cassl_msgs/msg/GraspTrial", "/head_camera/rgb/image_raw": "sensor_msgs/msg/Image",
          "/tf_static": "tf2_msgs/msg/TFMessage"}
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _port(start_node, process, timeout: float = 30.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = re.search(r"Foxglove WebSocket on ws://127\.0\.0\.1:(\d+)", start_node.output(process))
        if found:
            return int(found.group(1))
        assert process.poll() is None, start_node.output(process)
        time.sleep(0.1)
    raise AssertionError(start_node.output(process))


def test_a_foxglove_client_receives_a_trial_an_image_and_a_latched_topic(start_node, ros_node, spin_until,
                                                                         tmp_path):
    params = tmp_path / "viewer.yaml"
    params.write_text(json.dumps({"/**": {"ros__parameters": {
        "port": 0, "topics": list(TOPICS), "types": list(TOPICS.values()), "latched_topics": ["/tf_static"]}}}))
    static = TFMessage(transforms=[_transform()])
    ros_node.create_publisher(TFMessage, "/tf_static", LATCHED).publish(static)
    trials = ros_node.create_publisher(GraspTrial, "/cassl/trials", 10)
    images = ros_node.create_publisher(Image, "/head_camera/rgb/image_raw", 10)
    port = _port(start_node, start_node("viewer", params))
    store, got = cassl_typestore(), {}
    with connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"],
                 open_timeout=10) as ws:
        channels = {}
        while len(channels) < len(TOPICS):
            msg = json.loads(ws.recv(timeout=10))
            if msg["op"] == "advertise":
                channels.update({c["id"]: c for c in msg["channels"]})
        assert {c["topic"]: (c["encoding"], c["schemaName"], c["schemaEncoding"]) for c in channels.values()} == \
            {t: ("cdr", ty, "ros2msg") for t, ty in TOPICS.items()}
        ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": i, "channelId": c}
                                                                 for i, c in enumerate(channels)]}))
        topic_of = {i: channels[c]["topic"] for i, c in enumerate(channels)}
        spin_until(ros_node, lambda: trials.get_subscription_count() and images.get_subscription_count(), 20)
        frame = to_image_msg(np.full((4, 6, 3), 7, np.uint8), "rgb8", "head_camera_rgb_optical_frame")
        deadline = time.monotonic() + 30
        while len(got) < len(TOPICS) and time.monotonic() < deadline:
            trials.publish(GraspTrial(trial_id=41, object_id="mug"))
            images.publish(frame)
            try:
                data = ws.recv(timeout=0.3)
            except TimeoutError:
                continue
            if isinstance(data, bytes) and data[0] == 1:  # MessageData: op, subscription id, log time, payload
                subscription, _ = struct.unpack_from("<IQ", data, 1)
                topic = topic_of[subscription]
                got[topic] = store.deserialize_cdr(data[13:], TOPICS[topic])
    assert set(got) == set(TOPICS), f"received {sorted(got)}"
    assert (got["/cassl/trials"].trial_id, got["/cassl/trials"].object_id) == (41, "mug")
    assert (got["/head_camera/rgb/image_raw"].width, got["/head_camera/rgb/image_raw"].encoding) == (6, "rgb8")
    assert got["/tf_static"].transforms[0].child_frame_id == "grasp_frame"


def _transform():
    from geometry_msgs.msg import TransformStamped

    t = TransformStamped(child_frame_id="grasp_frame")
    t.header.frame_id = "gripper_link"
    t.transform.rotation.w = 1.0
    return t


@pytest.mark.parametrize("port", [-1, 70000])
def test_a_bad_port_is_refused_in_one_line(start_node, port, tmp_path):
    process = start_node("viewer", parameters={"port": port, "topics": "[/cassl/trials]",
                                               "types": "[cassl_msgs/msg/GraspTrial]"})
    assert process.wait(30) != 0
    assert "viewer: port must be 0..65535" in start_node.output(process)


def test_run_view_adds_the_viewer_and_several_robots_give_it_each_robots_topics():
    import dataclasses

    from cassl.commands.run import add_arguments
    from cassl.launch.experiment import GRAPHS, VIEWER
    from cassl.launch.graph import load_graph
    from cassl.launch.robots import with_robots

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert parser.parse_args(["--view"]).view == 8765 and parser.parse_args([]).view is None
    with pytest.raises(SystemExit):
        parser.parse_args(["--view", "70000"])
    graph = load_graph(GRAPHS / "cassl.yaml")
    graph = with_robots(dataclasses.replace(graph, nodes=(*graph.nodes, VIEWER)), 2)
    (viewer,) = [n for n in graph.nodes if n.node == "viewer"]
    topics, latched = viewer.parameters["topics"], viewer.parameters["latched_topics"]
    assert topics.count("/cassl/trials") == 1 and {"/robot_0/tf", "/robot_1/tf"} <= set(topics)
    assert set(latched) == {f"/robot_{i}/{t}" for i in (0, 1) for t in ("robot_description", "tf_static")}
