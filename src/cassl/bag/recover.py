"""Recover a bag whose recorder was killed (no metadata.yaml, no MCAP summary), or a closed bag whose
storage file was damaged (truncated by a copy or a full disk), into a complete bag.

What the storage files hold is read back record by record up to the first unreadable one and written to
a new, complete bag beside the original, which is left untouched. A truncated last record is dropped.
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
from cassl_base.errors import ConfigError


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


def is_damaged(bag: Path) -> bool:
    """True when the bag has a metadata.yaml and storage files but rosbags cannot read all its messages."""
    from rosbags.rosbag2 import Reader

    if not bag.is_dir() or not (bag / "metadata.yaml").exists() or not any(_storage_files(bag)):
        return False
    try:
        with Reader(bag) as reader:
            for _ in reader.messages():
                pass
    except Exception:  # the storage plugins raise many types for a damaged file
        return True
    return False


def recover_bag(bag: Path, output: Path | None = None) -> tuple[Path, dict[str, int]]:
    """Write the readable messages of `bag` to a complete bag; return its path and message counts per topic."""
    bag = Path(bag)
    if not needs_recovery(bag) and not is_damaged(bag):
        raise ConfigError(f"{bag}: not a bag in need of recovery (no storage file, or closed and readable)")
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
        if not any(Path(tmp, path.name + suffix).exists() for suffix in ("-journal", "-wal")):
            _trim_to_whole_pages(Path(tmp) / path.name)  # a closed file cut short; a killed one's journal repairs it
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
        except sqlite3.DatabaseError:  # a page a truncated file lacks: what was read before it is kept
            return
        finally:
            db.close()


def _trim_to_whole_pages(db_file: Path) -> None:
    """sqlite refuses a file shorter than its header's page count (offset 28): cut a truncated file to its
    whole pages and write their number there, so that the pages it still holds can be read."""
    with db_file.open("r+b") as f:
        header = f.read(100)
        page_size = int.from_bytes(header[16:18], "big") if len(header) == 100 else 0
        page_size = 65536 if page_size == 1 else page_size
        if not header.startswith(b"SQLite format 3\0") or page_size < 512:
            return
        pages = f.seek(0, 2) // page_size
        if int.from_bytes(header[28:32], "big") > pages:
            f.truncate(pages * page_size)
            f.seek(28)
            f.write(pages.to_bytes(4, "big"))
