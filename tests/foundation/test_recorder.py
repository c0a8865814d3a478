"""The recorder node writes a 30 Hz RGB-D stream and trial records to a bag that plain rosbags reads back."""

import os
import re
import signal
import time

import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader

from cassl.bag.recover import recover_bag
from cassl.demo.pattern import pattern_frame
from cassl_msgs.msg import GraspTrial

FRAMES = 90  # 3 s at 30 Hz
TRIALS = 20
TOPICS = {
    "/head_camera/rgb/image_raw": "sensor_msgs/msg/Image",
    "/head_camera/depth_registered/image_raw": "sensor_msgs/msg/Image",
    "/head_camera/rgb/camera_info": "sensor_msgs/msg/CameraInfo",
    "/cassl/trials": "cassl_msgs/msg/GraspTrial",
}


def recorder_params(tmp_path, storage: str, flush_period: float = 1.0) -> dict:
    topics = ",".join(TOPICS)
    types = ",".join(TOPICS.values())
    return {"bag_dir": str(tmp_path / "bags"), "bag_name": "rec", "storage": storage, "topics": f"[{topics}]",
            "types": f"[{types}]", "flush_topics": "[/cassl/trials]", "flush_period": flush_period}


def record_stream(start_node, ros_node, spin_until, params: dict, camera_subscribers: int = 1):
    """Start the recorder, then a camera publishing FRAMES frames once `camera_subscribers` listen,
    and publish TRIALS trial records."""
    recorder = start_node("recorder", parameters=params)
    trials = ros_node.create_publisher(GraspTrial, "/cassl/trials", QoSProfile(depth=100,
                                       reliability=ReliabilityPolicy.RELIABLE))
    assert spin_until(ros_node, lambda: all(ros_node.count_subscribers(t) > 0 for t in TOPICS), 20), \
        "recorder did not subscribe"
    camera = start_node("pattern_camera", parameters={"rate": 30.0, "count": FRAMES,
                                                       "wait_for_subscribers": camera_subscribers})
    for i in range(TRIALS):
        trial = GraspTrial(session="rec", trial_id=i, success=i % 3 == 0, object_id=f"obj{i}")
        trial.controls.force = 15.0 + i
        trials.publish(trial)
        spin_until(ros_node, lambda: False, 0.05)
    return recorder, camera


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_recorder_loses_nothing_and_plain_rosbags_and_mcap_read_it(storage, tmp_path, start_node, ros_node, spin_until):
    recorder, camera = record_stream(start_node, ros_node, spin_until, recorder_params(tmp_path, storage))
    assert camera.wait(30) == 0
    bag = tmp_path / "bags" / "rec"
    assert _settled(bag, quiet=2.5, timeout=60)  # everything received and flushed (flush_period 1 s)
    os.killpg(recorder.pid, signal.SIGINT)
    assert recorder.wait(15) == 0
    assert (bag / "metadata.yaml").exists()
    with AnyReader([bag]) as reader:  # no project code: the message definitions come from the bag
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert {c.topic: c.msgtype for c in reader.connections} == TOPICS
        assert counts == {**{t: FRAMES for t in list(TOPICS)[:3]}, "/cassl/trials": TRIALS}, counts
        qos = [c.ext.offered_qos_profiles for c in reader.connections]
        assert all(q and q[0].depth == 100 for q in qos)
        rgb_seen, depth_seen, trial_ids = set(), set(), []
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.msgtype == "sensor_msgs/msg/Image":
                index = round((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9) * 30)
                rgb, depth = pattern_frame(index)
                assert msg.header.frame_id == "head_camera_rgb_optical_frame"
                if msg.encoding == "rgb8":
                    assert np.array_equal(msg.data.reshape(480, 640, 3), rgb)
                    rgb_seen.add(index)
                else:
                    assert msg.encoding == "32FC1"
                    assert np.array_equal(msg.data.view("<f4").reshape(480, 640), depth)
                    depth_seen.add(index)
            elif conn.msgtype == "cassl_msgs/msg/GraspTrial":
                trial_ids.append(msg.trial_id)
                assert msg.controls.force == 15.0 + msg.trial_id and msg.object_id == f"obj{msg.trial_id}"
        assert rgb_seen == depth_seen == set(range(FRAMES))
        assert trial_ids == list(range(TRIALS))
    if storage == "mcap":  # and the independent mcap reader reads it too
        from mcap_ros2.reader import read_ros2_messages

        (mcap_file,) = bag.glob("*.mcap")
        trial_ids = [m.ros_msg.trial_id for m in read_ros2_messages(str(mcap_file), topics=["/cassl/trials"])]
        assert trial_ids == list(range(TRIALS))


def _settled(bag, quiet: float, timeout: float) -> bool:
    """Wait until the bag's files have not changed for `quiet` seconds (the writer is idle, its last flush
    done); False after `timeout`."""
    def size() -> int:
        return sum(f.stat().st_size for f in bag.glob("*") if f.is_file())

    deadline, last, since = time.monotonic() + timeout, -1, time.monotonic()
    while time.monotonic() < deadline:
        now = size()
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return True
        time.sleep(0.1)
    return False


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_killed_recorder_bag_is_recovered_with_every_flushed_trial(storage, tmp_path, start_node, ros_node,
                                                                   spin_until):
    from sensor_msgs.msg import Image

    from cassl.cli import main

    seen: list[Image] = []
    ros_node.create_subscription(Image, "/head_camera/rgb/image_raw", seen.append, 100)
    recorder, camera = record_stream(start_node, ros_node, spin_until,
                                     recorder_params(tmp_path, storage, flush_period=0.5), camera_subscribers=2)
    assert camera.wait(30) == 0  # every frame delivered (the camera waits for the acknowledgements)
    bag = tmp_path / "bags" / "rec"
    assert _settled(bag, quiet=3 * 0.5, timeout=60), "the recorder kept writing"  # written and flushed
    os.killpg(recorder.pid, signal.SIGKILL)
    recorder.wait(5)
    assert not (bag / "metadata.yaml").exists()
    assert main(["bag", "recover", str(bag)]) == 0
    with AnyReader([tmp_path / "bags" / "rec-recovered"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        trials = [reader.deserialize(raw, c.msgtype).trial_id for c, _, raw in
                  reader.messages([c for c in reader.connections if c.topic == "/cassl/trials"])]
    assert trials == list(range(TRIALS))  # flushed after each record: none lost
    # what was flushed before the kill is recovered: here the whole stream (a recorder killed while it
    # writes loses what its writer thread had not flushed yet: at least flush_period, more when it lags)
    assert counts["/head_camera/rgb/image_raw"] == FRAMES


@pytest.fixture
def small_disk(tmp_path):
    """A 2 MB tmpfs under tmp_path (needs root, as this project's machines and CI run)."""
    import subprocess

    mount = tmp_path / "small"
    mount.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)], capture_output=True).returncode:
        pytest.skip("mounting a tmpfs needs root")
    yield mount
    subprocess.run(["umount", "-l", str(mount)], check=False)


def test_a_full_disk_ends_the_recorder_with_one_line_and_exit_4(small_disk, tmp_path, start_node, ros_node,
                                                                 spin_until):
    params = recorder_params(small_disk, "mcap", flush_period=0.2)
    recorder, camera = record_stream(start_node, ros_node, spin_until, params)  # 90 frames of 1.5 MB
    assert recorder.wait(30) == 4
    camera.wait(30)
    out = start_node.output(recorder)
    errors = [line for line in out.splitlines() if "ERROR" in line or "Traceback" in line or "Error" in line]
    assert len(errors) == 1, out
    assert f"cannot write {small_disk / 'bags' / 'rec'}: No space left on device;" in errors[0]
    assert "trial records are safely in it; free space and run the same command again to resume" in errors[0]
    said = int(re.search(r"; (\d+) trial records are safely in it", errors[0])[1])
    _, counts = recover_bag(small_disk / "bags" / "rec", tmp_path / "recovered")  # what a reader finds
    assert counts.get("/cassl/trials", 0) == said, (counts, errors[0])
