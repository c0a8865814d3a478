"""Recorder throughput: the fastest 640x480 rgb8 + 32FC1 (+ CameraInfo) stream recorded with zero loss.

Runs the pattern camera and the recorder as separate processes (as under `cassl launch`) at rising
frame rates, reads each bag back and prints JSON: per rate, frames sent and recorded, messages/s and
MB/s; and the highest zero-loss rate. Usage: python benchmarks/recorder.py [--seconds 3] [--storage mcap]
"""

from __future__ import annotations

import argparse
import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rosbags.highlevel import AnyReader

from cassl.ros_env import claim_domain_id, ros_environment

TOPICS = ["/head_camera/rgb/image_raw", "/head_camera/depth_registered/image_raw", "/head_camera/rgb/camera_info"]
TYPES = ["sensor_msgs/msg/Image", "sensor_msgs/msg/Image", "sensor_msgs/msg/CameraInfo"]


def node(name: str, env: dict, cwd: Path, **params) -> subprocess.Popen:
    args = [sys.executable, "-m", "cassl.run_node", name, "--ros-args"]
    for key, value in params.items():
        args += ["-p", f"{key}:={value}"]
    return subprocess.Popen(args, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def run_rate(rate: float, seconds: float, storage: str, env: dict, work: Path) -> dict:
    frames = int(rate * seconds)
    bag_dir = work / f"rate{int(rate)}"
    recorder = node("recorder", env, work, bag_dir=str(bag_dir), bag_name="bag", storage=storage,
                    topics=f"[{','.join(TOPICS)}]", types=f"[{','.join(TYPES)}]", qos_depth=max(100, int(rate)))
    time.sleep(2.0)
    start = time.monotonic()
    camera = node("pattern_camera", env, work, rate=rate, count=frames, wait_for_subscribers=1,
                  qos_depth=max(30, int(rate)))
    camera.wait(seconds * 10 + 30)
    elapsed = time.monotonic() - start
    time.sleep(1.0)
    recorder.send_signal(signal.SIGINT)
    recorder.wait(60)
    with AnyReader([bag_dir / "bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        size = sum(p.stat().st_size for p in (bag_dir / "bag").iterdir())
        duration = reader.duration / 1e9
    recorded = min(counts.values())
    messages = sum(counts.values())
    return {
        "rate_hz": rate, "frames_sent": frames, "frames_recorded": recorded, "lost": frames - recorded,
        "messages_per_s": round(messages / max(duration, 1e-9), 1),
        "mb_per_s": round(size / 1e6 / max(duration, 1e-9), 1),
        "wall_s": round(elapsed, 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--storage", choices=["mcap", "sqlite3"], default="mcap")
    parser.add_argument("--rates", type=float, nargs="+", default=[30.0, 60.0, 120.0, 240.0])
    args = parser.parse_args()
    domain, _lock = claim_domain_id()
    with tempfile.TemporaryDirectory() as tmp:
        env = ros_environment(domain, "LOCALHOST", Path(tmp) / "logs")
        results = [run_rate(rate, args.seconds, args.storage, env, Path(tmp)) for rate in args.rates]
    zero_loss = [r for r in results if r["lost"] == 0]
    best = max(zero_loss, key=lambda r: r["rate_hz"]) if zero_loss else None
    print(json.dumps({
        "benchmark": "recorder", "storage": args.storage, "image": "640x480 rgb8 + 32FC1 + CameraInfo",
        "runs": results,
        "max_zero_loss_rate_hz": best["rate_hz"] if best else None,
        "zero_loss_messages_per_s": best["messages_per_s"] if best else None,
        "zero_loss_mb_per_s": best["mb_per_s"] if best else None,
    }, indent=2))


if __name__ == "__main__":
    main()
