"""control_msgs, built here from its definitions, has upstream's type hashes, so a real Fetch's (or a ROS
install's) drivers and our nodes match on the wire.

The expected RIHS01 hashes are those a ROS build of ros-controls/control_msgs generated (the jazzy definitions:
FollowJointTrajectory's feedback without the rolling-only `index` fields), read from the generated C headers
(`follow_joint_trajectory__struct.h`, `gripper_command__description.c`) of a public colcon build tree
(github.com/saahu27/aprs, aprs_ws/build/control_msgs). rosidl computes a hash from the names and types of
the fields of a type and of every type it uses, so a renamed, retyped, reordered or missing field changes it.
"""

import json
import sys
from pathlib import Path

import pytest

UPSTREAM = {
    "control_msgs/action/FollowJointTrajectory":
        "RIHS01_738ebcb7a2d7cfa42f9f1001cc99ce3a4383d1cfe508015d9be8485e4b1c66f6",
    "control_msgs/action/FollowJointTrajectory_Goal":
        "RIHS01_8a9060704b269608f5a340934cc26e66869dd14bdac29e2e7fd9ec8b9882d205",
    "control_msgs/action/FollowJointTrajectory_Result":
        "RIHS01_8002e99ed2c14c6faa522f2a93c26d744c5982f254f9e98ff9c6f19789bdb220",
    "control_msgs/action/FollowJointTrajectory_Feedback":
        "RIHS01_3fd0aaecf71725121ae1ff7f01098a5e0da581e672be18a6b2c286cb43d96b49",
    "control_msgs/action/GripperCommand":
        "RIHS01_e17c0e644eccf14bea84a0a93e0977182872c2eb7873ca6694900059b46dbc84",
    "control_msgs/action/GripperCommand_Goal":
        "RIHS01_607d9f41eb241e1922e90f02125e87ae6bfb78f7f64a71dc92630263d01f8b6d",
    "control_msgs/action/GripperCommand_Result":
        "RIHS01_bf512d5aa6a0e4fe4d8be22b2ec4a1973c3d250fa1f65e47450322c25c45c0a0",
    "control_msgs/action/GripperCommand_Feedback":
        "RIHS01_8f7c520077bab528bb9161ee3b83c81eee1f8aecadb8922ce82c79d667a819c4",
    "control_msgs/msg/GripperCommand":
        "RIHS01_57eb8f326c9889ca8bb34ead82cc94cc09bf6bc5c3b6c09546dca3a00b589890",
}


def _installed_hashes() -> dict[str, str]:
    """Every type hash rosidl wrote for the installed control_msgs (share/control_msgs/*/*.json)."""
    share = Path(sys.prefix) / "share" / "control_msgs"
    hashes = {}
    for path in share.glob("*/*.json"):
        for entry in json.loads(path.read_text())["type_hashes"]:
            hashes[entry["type_name"]] = entry["hash_string"]
    return hashes


@pytest.mark.parametrize("type_name", sorted(UPSTREAM))
def test_the_built_type_hashes_equal_upstreams(type_name):
    assert _installed_hashes()[type_name] == UPSTREAM[type_name]


def test_a_publisher_announces_upstreams_hash_on_the_wire(ros_node):
    """The hash rclpy's type support puts in the DDS endpoint is the one above (not only the JSON's)."""
    from control_msgs.msg import GripperCommand

    ros_node.create_publisher(GripperCommand, "hash_probe", 1)
    (info,) = ros_node.get_publishers_info_by_topic("hash_probe")
    assert str(info.topic_type_hash) == UPSTREAM["control_msgs/msg/GripperCommand"]


def test_the_jazzy_definitions_are_what_python_sees():
    from control_msgs.action import FollowJointTrajectory

    feedback = FollowJointTrajectory.Feedback.get_fields_and_field_types()
    assert "index" not in feedback and list(feedback)[:3] == ["header", "joint_names", "desired"]
    result = FollowJointTrajectory.Result
    assert (result.SUCCESSFUL, result.INVALID_GOAL, result.INVALID_JOINTS, result.OLD_HEADER_TIMESTAMP,
            result.PATH_TOLERANCE_VIOLATED, result.GOAL_TOLERANCE_VIOLATED) == (0, -1, -2, -3, -4, -5)


def test_tf2_msgs_built_here_has_the_hashes_of_jazzys_tf2_msgs():
    """tf2_msgs is built from ros2/geometry2's definitions; rosbags' own copy of Jazzy's types (an independent
    source) gives the same RIHS01 hashes."""
    from rosbags.typesys import Stores, get_typestore

    share = Path(sys.prefix) / "share" / "tf2_msgs"
    built = {e["type_name"]: e["hash_string"] for p in share.glob("msg/*.json")
             for e in json.loads(p.read_text())["type_hashes"]}
    jazzy = get_typestore(Stores.ROS2_JAZZY)
    for name in ("tf2_msgs/msg/TFMessage", "tf2_msgs/msg/TF2Error"):
        assert built[name] == jazzy.hash_rihs01(name)
