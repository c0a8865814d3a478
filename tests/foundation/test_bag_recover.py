"""`cassl bag recover` on a closed bag whose storage file was cut short (a copy cut short, a full disk)."""

from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from cassl.bag.typestore import cassl_typestore
from cassl.bag.writer import BagWriter
from cassl.cli import main

MESSAGES, FLUSH_EVERY = 200, 50


def text(i: int) -> str:
    return f"message {i} " + "x" * 1000


def closed_bag(path: Path, storage: str) -> Path:
    """MESSAGES 1 kB strings on /chat, message i stamped i + 1 ns, flushed every FLUSH_EVERY as the recorder does."""
    store = cassl_typestore()
    string = store.types["std_msgs/msg/String"]
    writer = BagWriter(path, storage)
    writer.add_topic("/chat", "std_msgs/msg/String")
    for i in range(MESSAGES):
        writer.write("/chat", i + 1, store.serialize_cdr(string(data=text(i)), "std_msgs/msg/String"))
        if i % FLUSH_EVERY == FLUSH_EVERY - 1:
            writer.flush()
    writer.close()
    return path


def read(bag: Path) -> list[tuple[int, str]]:
    with AnyReader([bag], default_typestore=cassl_typestore()) as reader:
        return [(t, reader.deserialize(raw, c.msgtype).data) for c, t, raw in reader.messages()]


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_truncated_bag_with_metadata_is_salvaged(storage, tmp_path, capsys):
    bag = closed_bag(tmp_path / "rec", storage)
    storage_file = next(p for p in bag.iterdir() if p.suffix in {".mcap", ".db3"})
    storage_file.write_bytes(storage_file.read_bytes()[: storage_file.stat().st_size * 6 // 10])
    assert (bag / "metadata.yaml").exists()
    assert main(["bag", "info", str(bag)]) == 2
    assert "(try `cassl bag recover`)" in capsys.readouterr().err
    assert main(["bag", "recover", str(bag)]) == 0
    salvaged = read(tmp_path / "rec-recovered")
    assert FLUSH_EVERY <= len(salvaged) < MESSAGES  # at least the first flushed part, not what was cut off
    assert salvaged == [(i + 1, text(i)) for i in range(len(salvaged))]  # what survives is intact and in order
    if storage == "mcap":
        assert len(salvaged) % FLUSH_EVERY == 0  # whole chunks: a flush closes one
    assert f"recovered {len(salvaged)} messages into {tmp_path / 'rec-recovered'}" in capsys.readouterr().out


def test_a_closed_readable_bag_is_not_recovered(tmp_path, capsys):
    bag = closed_bag(tmp_path / "rec", "mcap")
    assert main(["bag", "recover", str(bag)]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {bag}: not a bag in need of recovery (no storage file, or closed and readable)\n"
    assert not (tmp_path / "rec-recovered").exists()
