"""Run the backbone demo: launch config/graphs/demo.yaml (test camera, policy echo, recorder) as separate
processes, call the policy service from this process, stop the graph with SIGINT, then read the bag back
with plain rosbags and print what it holds.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from cassl.cli import domain_id
from cassl.ros_env import claim_domain_id, ros_environment

GRAPH = Path(__file__).resolve().parents[3] / "config" / "graphs" / "demo.yaml"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seconds", type=float, default=5.0, help="seconds to record after the last policy call")
    parser.add_argument("--requests", type=int, default=10, help="policy service calls to make")
    parser.add_argument("--domain-id", type=domain_id,
                        help="ROS_DOMAIN_ID, 0..232 (default: a free one on this machine)")
    parser.add_argument("--run-dir", type=Path, help="output folder (default runs/demo-TIME)")


def run(args: argparse.Namespace) -> int:
    run_dir = (args.run_dir or Path("runs") / time.strftime("demo-%Y%m%d-%H%M%S")).resolve()
    domain, _lock = (args.domain_id, None) if args.domain_id is not None else claim_domain_id()
    env = ros_environment(domain, log_dir=run_dir / "logs")
    os.environ.update(env)
    launch = subprocess.Popen(
        [sys.executable, "-m", "cassl.cli", "launch", str(GRAPH), "--run-dir", str(run_dir)], env=env,
    )
    try:
        answered = call_policy(args.requests, args.seconds)
    finally:
        launch.send_signal(signal.SIGINT)
        code = launch.wait(30)
    print(f"graph stopped with exit code {code}; {answered}/{args.requests} policy calls answered")
    return summarize(sorted((run_dir / "bags").iterdir()), answered) if code == 0 else code


def call_policy(requests: int, seconds: float) -> int:
    """Wait for a camera frame, call the policy service `requests` times, record `seconds` more."""
    import rclpy
    from sensor_msgs.msg import Image

    from cassl_msgs.msg import DetectedObject
    from cassl_msgs.srv import GetGraspPolicy

    rclpy.init()
    node = rclpy.create_node("demo_client")
    frames: list[Image] = []
    node.create_subscription(Image, "/head_camera/rgb/image_raw", frames.append, 10)
    client = node.create_client(GetGraspPolicy, "/policy/get_grasp")
    start = time.monotonic()
    answered = 0
    try:
        while not frames or not client.service_is_ready():
            rclpy.spin_once(node, timeout_sec=0.1)
            if time.monotonic() - start > 30:
                raise RuntimeError("the demo graph did not come up within 30 s")
        for i in range(requests):
            request = GetGraspPolicy.Request(image=frames[-1], mode=GetGraspPolicy.Request.MODE_RANDOM, seed=i)
            request.object = DetectedObject(id=0)
            request.object.bbox.x_offset, request.object.bbox.y_offset = 200 + 10 * i, 150
            request.object.bbox.width, request.object.bbox.height = 160, 120
            future = client.call_async(request)
            rclpy.spin_until_future_complete(node, future, timeout_sec=5.0)
            answered += bool(future.result() and future.result().success)
        last = time.monotonic()
        while time.monotonic() - last < seconds:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.shutdown()
    return answered


def summarize(bags: list[Path], expected_trials: int) -> int:
    """Print the bag's topics and counts (read with plain rosbags) and check the trial records."""
    from rosbags.highlevel import AnyReader

    with AnyReader(bags) as reader:
        print(f"bag {', '.join(str(b) for b in bags)}: {reader.message_count} messages, {reader.duration / 1e9:.1f} s")
        trials = 0
        for conn in reader.connections:
            print(f"  {conn.topic:44s} {conn.msgtype:28s} {conn.msgcount:6d}")
            trials += conn.msgcount if conn.msgtype == "cassl_msgs/msg/GraspTrial" else 0
    print(f"trial records: {trials} of {expected_trials} expected")
    return 0 if trials == expected_trials else 1
