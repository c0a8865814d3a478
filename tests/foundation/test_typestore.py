"""The rosbags typestore holds our types from the same .msg files cmake builds, with the same type hashes."""

import json

import pytest
from rclpy.serialization import serialize_message

from cassl.bag.typestore import cassl_typestore, msg_dir

MESSAGES = sorted(p.stem for p in msg_dir().glob("*.msg"))


def test_every_message_is_registered():
    assert MESSAGES == ["DetectedObject", "DetectedObjects", "GraspControls", "GraspTrial"]
    store = cassl_typestore()
    assert all(f"cassl_msgs/msg/{name}" in store.fielddefs for name in MESSAGES)


@pytest.mark.parametrize("name", MESSAGES)
def test_type_hash_matches_rosidl(name):
    rosidl = json.loads((msg_dir() / f"{name}.json").read_text())
    expected = next(h["hash_string"] for h in rosidl["type_hashes"] if h["type_name"] == f"cassl_msgs/msg/{name}")
    assert cassl_typestore().hash_rihs01(f"cassl_msgs/msg/{name}") == expected


def test_rclpy_bytes_decode_with_rosbags():
    from cassl_msgs.msg import GraspTrial

    trial = GraspTrial(session="s", trial_id=7, object_id="mug", success=True)
    trial.controls.force, trial.controls.bins = 42.5, [1, 2, 3, 4, 2, 19]
    decoded = cassl_typestore().deserialize_cdr(serialize_message(trial), "cassl_msgs/msg/GraspTrial")
    assert (decoded.session, decoded.trial_id, decoded.object_id, decoded.success) == ("s", 7, "mug", True)
    assert decoded.controls.force == 42.5 and decoded.controls.bins.tolist() == [1, 2, 3, 4, 2, 19]
