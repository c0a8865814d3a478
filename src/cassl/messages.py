"""ROS message types and subscriptions by name, for the nodes that take any topic they are told of (recorder,
viewer) and for replaying a bag."""

from __future__ import annotations

import importlib

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from cassl_base.errors import ConfigError


def message_class(msgtype: str) -> type:
    """Import the rclpy class of a type name like 'sensor_msgs/msg/Image'."""
    package, kind, name = (msgtype.split("/") + ["", ""])[:3]
    if kind not in {"msg"} or not package or not name:
        raise ConfigError(f"bad message type '{msgtype}': expected PACKAGE/msg/NAME")
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise ConfigError(f"unknown message type '{msgtype}'") from None


def topic_qos(depth: int, best_effort: bool = False, latched: bool = False) -> QoSProfile:
    """Keep-last `depth`, reliable unless `best_effort`, transient local when `latched` (as /tf_static)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
