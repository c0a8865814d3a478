"""A rosbag2 writer (rosbags) that can be flushed, so a killed recorder leaves a recoverable bag behind."""

from __future__ import annotations

import os
import queue
import threading
from pathlib import Path

from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import StoragePlugin, Writer

from cassl.bag.typestore import cassl_typestore
from cassl_base.errors import ConfigError

STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


class BagWriter:
    """Writes serialized messages to one rosbag2 bag (MCAP or sqlite3), adding topics as they come.

    `flush()` makes everything written so far durable: for MCAP it closes the pending chunk and syncs
    the file; for sqlite3 it commits the transaction. Until `close()`, the bag has no metadata.yaml
    (and an MCAP file has no summary); `cassl bag recover` turns such a bag into a complete one.
    """

    def __init__(self, path: Path, storage: str = "mcap") -> None:
        if storage not in STORAGES:
            raise ConfigError(f"unknown bag storage '{storage}'; use one of {', '.join(STORAGES)}")
        self.path = Path(path)
        self.storage = storage
        self.typestore = cassl_typestore()
        self._writer = Writer(self.path, version=Writer.VERSION_LATEST, storage_plugin=STORAGES[storage])
        self._writer.open()
        self._connections: dict[str, Connection] = {}
        self.counts: dict[str, int] = {}  # messages written, by topic
        self.durable: dict[str, int] = {}  # of those, the ones on disk when the last flush returned

    def add_topic(
        self, topic: str, msgtype: str, qos: list[Qos] | None = None, msgdef: str | None = None,
        rihs01: str | None = None,
    ) -> None:
        """Register a topic; the definition comes from the typestore unless msgdef and rihs01 are given."""
        if topic in self._connections:
            return
        if msgdef is None and msgtype not in self.typestore.fielddefs:
            raise ConfigError(f"topic {topic}: unknown message type '{msgtype}'")
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=self.typestore, msgdef=msgdef, rihs01=rihs01, offered_qos_profiles=qos or [],
        )
        self.counts[topic] = 0

    def has_topic(self, topic: str) -> bool:
        return topic in self._connections

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        """Write one serialized (CDR) message on a registered topic."""
        self._writer.write(self._connections[topic], timestamp_ns, data)
        self.counts[topic] += 1

    def flush(self) -> None:
        """Make every message written so far durable on disk."""
        storage = self._writer.storage
        if self.storage == "mcap":
            if storage.chunk.bio.tell():
                storage.close_chunk()
            storage.bio.flush()
            os.fsync(storage.bio.fileno())
        else:
            storage.conn.commit()
        self.durable = dict(self.counts)

    def close(self) -> None:
        """Finish the bag: summary, metadata.yaml."""
        self._writer.close()


class ThreadedBagWriter:
    """A BagWriter owned by a thread of its own, fed through a queue: safe to call from any thread.

    sqlite3 connections only work in the thread that made them, and disk writes should not hold up
    DDS callbacks, so callbacks only enqueue. A write error stops the thread and is raised by the
    next call. When the disk falls behind, at most `max_backlog` bytes wait: beyond that a message is
    dropped (counted in `dropped`, by topic) unless it is flushed (the records that must be kept), so a
    slow disk costs camera frames, not the machine's memory.
    """

    _FLUSH, _CLOSE = object(), object()

    def __init__(self, path: Path, storage: str, topics: list[tuple[str, str, list[Qos]]],
                 max_backlog: int = 512 * 2**20) -> None:
        self.max_backlog = max_backlog
        self.dropped: dict[str, int] = {}
        self._backlog = 0  # bytes queued and not written yet
        self._lock = threading.Lock()
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._error: BaseException | None = None
        ready: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, args=(path, storage, topics, ready), name="bag-writer")
        self._thread.start()
        self._writer: BagWriter | None = ready.get()
        if self._writer is None:
            self._thread.join()
            raise self._error

    @property
    def path(self) -> Path:
        return self._writer.path

    @property
    def counts(self) -> dict[str, int]:
        return dict(self._writer.counts)

    @property
    def durable(self) -> dict[str, int]:
        """Messages on disk by topic, as of the last flush that returned (what a reader finds after a failure)."""
        return dict(self._writer.durable)

    def write(self, topic: str, timestamp_ns: int, data: bytes, flush: bool = False) -> bool:
        """Queue a message; False when it was dropped (the backlog is full and it is not flushed)."""
        self._check()
        with self._lock:
            if not flush and self._backlog + len(data) > self.max_backlog:
                self.dropped[topic] = self.dropped.get(topic, 0) + 1
                return False
            self._backlog += len(data)
        self._queue.put((topic, timestamp_ns, data, flush))
        return True

    def flush(self) -> None:
        self._check()
        self._queue.put(self._FLUSH)

    def close(self) -> None:
        """Write what is queued, finish the bag and stop the thread."""
        if self._thread.is_alive():
            self._queue.put(self._CLOSE)
            self._thread.join()
        self._check()

    def _check(self) -> None:
        if self._error is not None:
            raise RuntimeError(f"bag writer for {self._writer.path} failed: {self._error}") from self._error

    def _run(self, path: Path, storage: str, topics, ready: queue.SimpleQueue) -> None:
        try:
            writer = BagWriter(path, storage)
            for topic, msgtype, qos in topics:
                writer.add_topic(topic, msgtype, qos)
        except BaseException as exc:  # reported to the constructor's caller
            self._error = exc
            ready.put(None)
            return
        ready.put(writer)
        try:
            while (item := self._queue.get()) is not self._CLOSE:
                if item is self._FLUSH:
                    writer.flush()
                else:
                    topic, timestamp_ns, data, flush = item
                    writer.write(topic, timestamp_ns, data)
                    if flush:
                        writer.flush()
                    with self._lock:
                        self._backlog -= len(data)
        except BaseException as exc:  # disk full, I/O error: keep what is written, report on the next call
            self._error = exc
        try:
            writer.close()
        except BaseException as exc:  # the same disk: reported on the next call, not as a thread's traceback
            self._error = self._error or exc
