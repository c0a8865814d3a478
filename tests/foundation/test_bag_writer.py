"""ThreadedBagWriter when the disk falls behind: at most `max_backlog` bytes wait, later messages are dropped
and counted, never the flushed ones (the trial records), and everything queued is in the bag once closed."""

import threading

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from cassl.bag import writer as writer_module
from cassl.bag.writer import ThreadedBagWriter

STRING = get_typestore(Stores.ROS2_JAZZY).types["std_msgs/msg/String"]


def _message(text: str) -> bytes:
    return get_typestore(Stores.ROS2_JAZZY).serialize_cdr(STRING(data=text), "std_msgs/msg/String")


def test_a_slow_disk_drops_frames_beyond_the_backlog_but_never_flushed_records(tmp_path, monkeypatch):
    disk = threading.Event()  # the "disk" writes nothing until set
    real_write = writer_module.BagWriter.write
    monkeypatch.setattr(writer_module.BagWriter, "write", lambda self, *a: (disk.wait(10), real_write(self, *a)))
    payload = _message("x" * 1000)
    writer = ThreadedBagWriter(tmp_path / "bag", "mcap", [("/frames", "std_msgs/msg/String", []),
                                                          ("/trials", "std_msgs/msg/String", [])],
                               max_backlog=3 * len(payload))
    kept = [writer.write("/frames", k, payload) for k in range(5)]
    trials = [writer.write("/trials", 10 + k, _message(f"trial {k}"), flush=True) for k in range(3)]
    assert kept == [True, True, True, False, False] and all(trials)
    assert writer.dropped == {"/frames": 2}
    disk.set()
    writer.close()
    assert writer.counts == {"/frames": 3, "/trials": 3}
    with AnyReader([tmp_path / "bag"]) as reader:
        assert sorted(c.topic for c, _, _ in reader.messages()) == ["/frames"] * 3 + ["/trials"] * 3
