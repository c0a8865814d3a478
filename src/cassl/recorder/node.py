"""Recorder: raw (serialized) subscriptions to configured topics, written to one rosbag2 bag per start.

Parameters (config/recorder.yaml): `bag_dir` and `bag_name` (default: recorder start time), `storage`
(mcap or sqlite3), `topics` and `types` (parallel lists: topic name and message type, e.g.
sensor_msgs/msg/Image), `best_effort_topics`, `latched_topics` (transient local, as /tf_static), `qos_depth`,
`flush_period` [s] and `flush_topics` (topics flushed to disk right after each message, e.g. the trial
records). The bag is closed cleanly on SIGINT/SIGTERM; after SIGKILL, at most `flush_period` seconds of
messages are lost, none of `flush_topics`, and `cassl bag recover` completes the bag. When the bag cannot be
written (a full disk, an I/O error), the recorder says so in one line (the bag, the trial records safely in
it, that the same command resumes) and exits with EXIT_DISK_FULL (4), which stops the graph. When the disk
falls behind, at most `max_backlog_mb` of messages wait for it; beyond that messages are dropped (never those
of `flush_topics`), with a warning, and counted when the bag closes.
"""

from __future__ import annotations

import time
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

from cassl.bag.writer import ThreadedBagWriter
from cassl.messages import message_class, topic_qos
from cassl_base.codes import TRIALS_TOPIC
from cassl_base.errors import EXIT_DISK_FULL, ConfigError, NodeFinished


def unique_bag_path(bag_dir: Path, name: str) -> Path:
    """bag_dir/name, or bag_dir/name_N with the first N that does not exist yet."""
    path, n = bag_dir / name, 1
    while path.exists():
        path, n = bag_dir / f"{name}_{n}", n + 1
    return path


class RecorderNode(Node):
    """Writes every message of the configured topics to a bag, flushing periodically."""

    single_threaded = True  # every callback in the default group, one at a time: one thread serves them as well

    def __init__(self, **kwargs) -> None:
        super().__init__("recorder", **kwargs)
        p = self.declare_parameter
        bag_dir = Path(str(p("bag_dir", "bags").value))
        bag_name = str(p("bag_name", "").value) or time.strftime("cassl_%Y%m%d_%H%M%S")
        storage = str(p("storage", "mcap").value)
        topics = list(p("topics", [""]).value)
        types = list(p("types", [""]).value)
        best_effort = set(p("best_effort_topics", [""]).value) - {""}
        latched = set(p("latched_topics", [""]).value) - {""}
        depth = int(p("qos_depth", 100).value)
        flush_period = float(p("flush_period", 1.0).value)
        max_backlog_mb = float(p("max_backlog_mb", 512.0).value)
        self.flush_topics = set(p("flush_topics", [""]).value) - {""}
        topics, types = [t for t in topics if t], [t for t in types if t]
        if not topics or len(topics) != len(types):
            raise ConfigError("parameters 'topics' and 'types' must be non-empty lists of the same length")
        if flush_period <= 0 or max_backlog_mb <= 0:
            raise ConfigError("parameters 'flush_period' and 'max_backlog_mb' must be > 0")
        classes = {topic: message_class(msgtype) for topic, msgtype in zip(topics, types)}
        qos = {topic: topic_qos(depth, topic in best_effort, topic in latched) for topic in topics}
        self.writer = ThreadedBagWriter(
            unique_bag_path(bag_dir, bag_name), storage,
            [(topic, msgtype, [bag_qos(qos[topic])]) for topic, msgtype in zip(topics, types)],
            max_backlog=int(max_backlog_mb * 2**20),
        )
        self.get_logger().info(f"recording {len(topics)} topics to {self.writer.path}")
        for topic in topics:
            self.create_subscription(classes[topic], topic, lambda data, t=topic: self.record(t, data), qos[topic],
                                     raw=True)
        self.failed = False
        self.flush_timer = self.create_timer(flush_period, lambda: self._guarded(self.writer.flush))

    def record(self, topic: str, data: bytes) -> None:
        """Queue one serialized message, stamped with its receive time (system clock, like ros2 bag)."""
        def write() -> None:
            if not self.writer.write(topic, time.time_ns(), data, flush=topic in self.flush_topics):
                self.get_logger().warning(f"the disk is behind ({self.writer.max_backlog >> 20} MB queued): "
                                          f"dropping messages of {topic}", throttle_duration_sec=10.0)
        self._guarded(write)

    def _guarded(self, call) -> None:
        """Make a writer call; a write error ends the node with one line and EXIT_DISK_FULL."""
        if self.failed:
            raise NodeFinished(EXIT_DISK_FULL)
        try:
            call()
        except RuntimeError as exc:
            self.failed = True
            cause = exc.__cause__
            reason = getattr(cause, "strerror", None) or str(cause or exc)
            trials = self.writer.durable.get(TRIALS_TOPIC, 0)
            self.get_logger().error(
                f"cannot write {self.writer.path}: {reason}; {trials} trial records are safely in it; "
                "free space and run the same command again to resume")
            raise NodeFinished(EXIT_DISK_FULL) from None

    def destroy_node(self) -> None:
        """Close the bag (summary and metadata.yaml), then the node."""
        try:
            self.writer.close()
        except RuntimeError:
            if not self.failed:
                raise
            self.get_logger().warning(f"{self.writer.path} left unclosed: `cassl bag recover` salvages it")
        else:
            self.get_logger().info(f"closed {self.writer.path}: " +
                                   ", ".join(f"{t} {n}" for t, n in self.writer.counts.items()))
            if self.writer.dropped:
                self.get_logger().warning("dropped while the disk was behind: " +
                                          ", ".join(f"{t} {n}" for t, n in self.writer.dropped.items()))
        super().destroy_node()


def bag_qos(qos: QoSProfile) -> Qos:
    """The rosbags form of an rclpy QoS profile, for the bag's offered_qos_profiles metadata."""
    infinite = QosTime(sec=2147483647, nsec=4294967295)
    return Qos(
        history=QosHistory.KEEP_LAST, depth=qos.depth,
        reliability=QosReliability.RELIABLE if qos.reliability == ReliabilityPolicy.RELIABLE
        else QosReliability.BEST_EFFORT,
        durability=QosDurability.TRANSIENT_LOCAL if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        else QosDurability.VOLATILE, deadline=infinite, lifespan=infinite,
        liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=infinite, avoid_ros_namespace_conventions=False,
    )
