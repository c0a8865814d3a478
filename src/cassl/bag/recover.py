"""Recover a bag whose recorder was killed (no metadata.yaml, no MCAP summary) into a complete bag.

What the recorder flushed before it died is read back record by record and written to a new, complete
bag beside the original, which is left untouched. A truncated last record is dropped.
"""

from __future__ import annotations

import shutil
import sqlite3
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from rosbags.interfaces import Qos
from rosbags.rosbag2.metadata import parse_qos

from cassl.bag.writer import BagWriter
from cassl.errors import ConfigError


@dataclass(frozen=True)
class RawMessage:
    """A serialized message, or (data None) the declaration of a topic that may have none."""

    topic: str
    msgtype: str
    qos: list[Qos]
    timestamp: int = 0
    data: bytes | None = None


def needs_recovery(bag: Path) -> bool:
    """True when the bag folder holds storage files but no metadata.yaml (its recorder did not close it)."""
    return bag.is_dir() and not (bag / "metadata.yaml").exists() and any(_storage_files(bag))


def recover_bag(bag: Path, output: Path | None = None) -> tuple[Path, dict[str, int]]:
    """Write the readable messages of `bag` to a complete bag; return its path and message counts per topic."""
    bag = Path(bag)
    if not needs_recovery(bag):
        raise ConfigError(f"{bag}: not a bag in need of recovery (no storage file, or metadata.yaml present)")
    files = list(_storage_files(bag))
    output = Path(output) if output else bag.with_name(bag.name + "-recovered")
    if output.exists():
        raise ConfigError(f"{output} exists already")
    writer = BagWriter(output, "mcap" if files[0].suffix == ".mcap" else "sqlite3")
    try:
        for path in files:
            for msg in (_mcap_messages(path) if path.suffix == ".mcap" else _sqlite_messages(path)):
                writer.add_topic(msg.topic, msg.msgtype, msg.qos)
                if msg.data is not None:
                    writer.write(msg.topic, msg.timestamp, msg.data)
    finally:
        writer.close()
    return output, dict(writer.counts)


def _storage_files(bag: Path) -> Iterator[Path]:
    yield from sorted(p for p in bag.iterdir() if p.suffix in {".mcap", ".db3"})


def _mcap_messages(path: Path) -> Iterator[RawMessage]:
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str, list[Qos]]] = {}
    with path.open("rb") as stream:
        records = StreamReader(stream).records
        while True:
            try:
                record = next(records)
            except Exception:  # end of file, or the record being written when the recorder died
                return
            if isinstance(record, Schema):
                schemas[record.id] = record.name
            elif isinstance(record, Channel):
                qos = parse_qos(record.metadata.get("offered_qos_profiles", "[]"))
                channels[record.id] = (record.topic, schemas[record.schema_id], qos)
                yield RawMessage(*channels[record.id])
            elif isinstance(record, Message):
                topic, msgtype, qos = channels[record.channel_id]
                yield RawMessage(topic, msgtype, qos, record.log_time, bytes(record.data))


def _sqlite_messages(path: Path) -> Iterator[RawMessage]:
    # A killed writer leaves a hot journal that sqlite rolls back on open: do that on a copy.
    with tempfile.TemporaryDirectory() as tmp:
        for file in path.parent.glob(path.name + "*"):
            shutil.copy(file, tmp)
        db = sqlite3.connect(Path(tmp) / path.name)
        try:
            topics = {
                tid: (name, msgtype, parse_qos(qos) if qos else [])
                for tid, name, msgtype, qos in db.execute("SELECT id, name, type, offered_qos_profiles FROM topics")
            }
            for declaration in topics.values():
                yield RawMessage(*declaration)
            for tid, timestamp, data in db.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY id"):
                yield RawMessage(*topics[tid], timestamp, bytes(data))
        finally:
            db.close()
