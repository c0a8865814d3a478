"""Publish a bag's camera topics back into the graph: `cassl replay BAG [--rate 1.0] [--topics ...] [--loop]`.

By default every sensor_msgs/Image and sensor_msgs/CameraInfo topic of the bag is replayed (--topics picks
others, of any type rclpy can import). Messages go out as recorded: the serialized bytes from the bag,
unchanged (header stamps included), in recording order, with the recorded gaps between them divided by
--rate. Publishers are reliable, so they serve reliable and best-effort subscribers alike. For example,
to feed perception and the policy server without the sim. Runs in the caller's ROS environment
(ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE); Ctrl-C stops it.
"""

from __future__ import annotations

import argparse
import signal
import time
from pathlib import Path

from cassl.bag.trials import check_bags
from cassl_base.errors import ConfigError

CAMERA_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CameraInfo")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", type=Path, help="rosbag2 bag to replay")
    parser.add_argument("--rate", type=float, default=1.0, help="playback speed: 2 plays twice as fast")
    parser.add_argument("--topics", nargs="+", help="topics to publish (default: the bag's camera topics)")
    parser.add_argument("--loop", action="store_true", help="start again at the end, until interrupted")
    parser.add_argument("--wait-for", type=int, default=0, metavar="N",
                        help="wait until every topic has N subscribers before the first message")
    parser.add_argument("--qos-depth", type=int, default=100, help="publisher queue depth")


def run(args: argparse.Namespace) -> int:
    from rosbags.highlevel import AnyReader, AnyReaderError

    from cassl.bag.typestore import cassl_typestore

    if not args.rate > 0:
        raise ConfigError(f"--rate must be positive, got {args.rate}")
    check_bags([args.bag])
    try:
        with AnyReader([args.bag], default_typestore=cassl_typestore()) as reader:
            connections = select(reader.connections, args.topics)
            return publish(reader, connections, args)
    except (AnyReaderError, OSError) as e:
        raise ConfigError(f"cannot read {args.bag}: {e}") from None


def select(connections: list, topics: list[str] | None) -> list:
    """The connections to replay: the named topics, or every camera topic."""
    known = sorted({c.topic for c in connections})
    if topics is None:
        chosen = [c for c in connections if c.msgtype in CAMERA_TYPES]
        if not chosen:
            raise ConfigError(f"the bag has no camera topics ({' or '.join(CAMERA_TYPES)}); its topics: "
                              f"{', '.join(known)}")
        return chosen
    missing = [t for t in topics if t not in known]
    if missing:
        raise ConfigError(f"topics not in the bag: {', '.join(missing)}; its topics: {', '.join(known)}")
    return [c for c in connections if c.topic in topics]


def publish(reader, connections: list, args: argparse.Namespace) -> int:
    """Publish the connections' messages with the recorded timing; return 0 when done."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.signals import SignalHandlerOptions

    from cassl.messages import message_class, topic_qos

    signal.signal(signal.SIGINT, signal.default_int_handler)  # Ctrl-C: KeyboardInterrupt, even when started
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)  # with SIGINT ignored (a background job)
    node = rclpy.create_node("cassl_replay")
    try:
        qos = topic_qos(args.qos_depth)
        publishers = {c.topic: node.create_publisher(message_class(c.msgtype), c.topic, qos) for c in connections}
        while min(p.get_subscription_count() for p in publishers.values()) < args.wait_for:
            time.sleep(0.05)
        sent, rounds, began = 0, 0, None
        while True:
            start, first = time.monotonic(), None
            for connection, timestamp, raw in reader.messages(connections=connections):
                first = timestamp if first is None else first
                delay = start + (timestamp - first) * 1e-9 / args.rate - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                publishers[connection.topic].publish(bytes(raw))
                began = time.monotonic() if began is None else began
                sent += 1
            rounds += 1
            if not args.loop:
                break
        span = time.monotonic() - began if began is not None else 0.0
        for p in publishers.values():
            p.wait_for_all_acked(Duration(seconds=5.0))
        print(f"published {sent} messages on {len(publishers)} topics ({rounds} pass{'es' if rounds > 1 else ''}) "
              f"over {span:.3f} s")
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
