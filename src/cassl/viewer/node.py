"""`viewer`: the running graph served to Foxglove over its WebSocket protocol (the foxglove-sdk server), on
localhost by default: connect Foxglove to ws://127.0.0.1:8765 and open docs/foxglove/cassl_layout.json.

Parameters (config/viewer.yaml): `host` (127.0.0.1: this machine only; 0.0.0.0 serves the network), `port`
(8765; 0 picks a free one), `topics` and `types` (parallel lists, as the recorder's), `latched_topics`
(transient local, as /tf_static: the last message is sent again to each client that subscribes) and
`qos_depth`. Each topic is one channel of CDR messages with its ROS 2 message definition as the schema
(ros2msg, from rosbags' Jazzy typestore with cassl_msgs), stamped with the time it was received. The line
"viewer: Foxglove WebSocket on ws://HOST:PORT" says where it listens.
"""

from __future__ import annotations

import threading
import time

import foxglove
from foxglove.websocket import ServerListener
from rclpy.node import Node

from cassl.bag.typestore import cassl_typestore
from cassl.messages import message_class, topic_qos
from cassl_base.errors import ConfigError


class _Latched(ServerListener):
    """Sends a latched topic's last message again when a client subscribes to it."""

    def __init__(self) -> None:
        self.last: dict[str, tuple[foxglove.Channel, bytes]] = {}
        self.lock = threading.Lock()

    def on_subscribe(self, client, channel) -> None:
        with self.lock:
            kept = self.last.get(channel.topic)
        if kept is not None:
            kept[0].log(kept[1], log_time=time.time_ns())


class ViewerNode(Node):
    """Forwards every message of the configured topics to Foxglove clients."""

    def __init__(self, **kwargs) -> None:
        super().__init__("viewer", **kwargs)
        p = self.declare_parameter
        host, port = str(p("host", "127.0.0.1").value), int(p("port", 8765).value)
        topics = [t for t in p("topics", [""]).value if t]
        types = [t for t in p("types", [""]).value if t]
        latched = set(p("latched_topics", [""]).value) - {""}
        depth = int(p("qos_depth", 10).value)
        if not topics or len(topics) != len(types):
            raise ConfigError("viewer: parameters 'topics' and 'types' must be non-empty lists of the same length")
        if not 0 <= port <= 65535 or depth < 1:
            raise ConfigError("viewer: port must be 0..65535 and qos_depth >= 1")
        store = cassl_typestore()
        self.foxglove_context = foxglove.Context()
        self.listener = _Latched()
        try:
            self.server = foxglove.start_server(name="cassl", host=host, port=port, context=self.foxglove_context,
                                                server_listener=self.listener)
        except RuntimeError as exc:
            raise ConfigError(f"viewer: cannot serve on {host}:{port}: {exc}") from None
        for topic, msgtype in zip(topics, types):
            cls = message_class(msgtype)
            definition = store.generate_msgdef(msgtype)[0].encode()
            channel = foxglove.Channel(topic, message_encoding="cdr", context=self.foxglove_context,
                                       schema=foxglove.Schema(name=msgtype, encoding="ros2msg", data=definition))
            self.create_subscription(cls, topic, lambda data, c=channel, t=topic: self._forward(c, t, data),
                                     topic_qos(depth, latched=topic in latched), raw=True)
        self.latched = latched
        self.get_logger().info(f"viewer: Foxglove WebSocket on ws://{host}:{self.server.port} "
                               f"({len(topics)} topics)")

    def _forward(self, channel: foxglove.Channel, topic: str, data: bytes) -> None:
        if topic in self.latched:
            with self.listener.lock:
                self.listener.last[topic] = (channel, data)
        channel.log(data, log_time=time.time_ns())

    def destroy_node(self) -> None:
        self.server.stop()
        super().destroy_node()
