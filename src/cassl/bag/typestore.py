"""A rosbags typestore with the ROS 2 Jazzy types and ours, read from the cassl_msgs .msg files.

The .msg files are the single source of truth: cmake builds the ROS types from them, and this module
registers the very same files (installed under share/cassl_msgs, or the source tree) with rosbags.
"""

from __future__ import annotations

import os
import sys
from functools import lru_cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

SOURCE_TREE = Path(__file__).resolve().parents[3] / "cassl_msgs"


def msg_dir() -> Path:
    """Folder holding the cassl_msgs .msg files: installed share folder first, then the source tree."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p] + [sys.prefix]
    for prefix in prefixes:
        candidate = Path(prefix) / "share" / "cassl_msgs" / "msg"
        if candidate.is_dir():
            return candidate
    if (SOURCE_TREE / "msg").is_dir():
        return SOURCE_TREE / "msg"
    raise FileNotFoundError("cassl_msgs .msg files not found: run the setup step (scripts/setup.sh)")


def cassl_types() -> dict:
    """Type definitions of every cassl_msgs message, keyed 'cassl_msgs/msg/Name'."""
    types: dict = {}
    for path in sorted(msg_dir().glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"cassl_msgs/msg/{path.stem}"))
    return types


@lru_cache(maxsize=1)
def cassl_typestore() -> Typestore:
    """The Jazzy typestore with cassl_msgs registered (cached: build it once per process)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(cassl_types())
    return store
