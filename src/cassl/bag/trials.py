"""Trial records in bags: read for the offline commands (a clear error for a missing, unclosed or bad bag),
and written from GraspTrial messages (tools that convert data, tests)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from cassl.bag.recover import needs_recovery
from cassl.bag.typestore import cassl_typestore
from cassl.bag.writer import BagWriter
from cassl_base.codes import TRIALS_TOPIC
from cassl_base.errors import ConfigError

if TYPE_CHECKING:  # the learner (torch) is imported when the records are read, not at import
    from rosbags.typesys.store import Typestore

    from cassl_learner.datasets import TrialRecord


def check_bags(bags: list[Path]) -> None:
    """ConfigError for a bag that does not exist, is no bag or was never closed (it needs `cassl bag
    recover`)."""
    for bag in bags:
        if needs_recovery(bag):
            raise ConfigError(f"{bag} was not closed (its recorder was killed): run `cassl bag recover {bag}` "
                              "and use the recovered bag")
        if not bag.exists():
            raise ConfigError(f"{bag}: no such bag")
        if bag.is_dir() and not (bag / "metadata.yaml").exists():
            raise ConfigError(f"{bag} is not a rosbag2 bag (no metadata.yaml and no storage files)")


def trial_messages(bags: Sequence[str | Path], typestore: Typestore | None = None) -> Iterator[tuple[object, int]]:
    """Every GraspTrial message on /cassl/trials in the bags, with its log time [ns], in bag order.

    Each bag is read with the message definitions it was recorded with (a run's bags can span a change to
    GraspTrial: one reader over all of them would read every bag with the first one's). typestore defaults to
    cassl_typestore() (Jazzy + cassl_msgs)."""
    from rosbags.highlevel import AnyReader

    for path in bags:
        with AnyReader([Path(path)], default_typestore=typestore or cassl_typestore()) as reader:
            connections = [c for c in reader.connections if c.topic == TRIALS_TOPIC]
            for connection, log_time, raw in reader.messages(connections=connections):
                yield reader.deserialize(raw, connection.msgtype), log_time


def read_records(bags: Sequence[str | Path], typestore: Typestore | None = None) -> list[TrialRecord]:
    """Every trial in the given bags as a TrialRecord, deduplicated across overlapping bags."""
    from cassl_learner.datasets import deduplicate, record_from_message

    return deduplicate(record_from_message(msg) for msg, _ in trial_messages(bags, typestore))


@contextmanager
def read_errors(bags: list[Path]) -> Iterator[None]:
    """Reading the bags: ConfigError with a one-line reason for an unreadable bag or invalid records."""
    from rosbags.highlevel import AnyReaderError

    from cassl_learner.datasets import DatasetError

    try:
        yield
    except (AnyReaderError, OSError) as e:
        raise ConfigError(f"cannot read {', '.join(map(str, bags))}: {e}") from None
    except DatasetError as e:
        raise ConfigError(str(e)) from None


def load_trials(bags: list[Path]) -> list[TrialRecord]:
    """The trial records of the bags, deduplicated; ConfigError with a one-line reason for a bad bag."""
    check_bags(bags)
    with read_errors(bags):
        return read_records(bags)


def write_trials(path: Path, trials, close: bool = True) -> None:
    """A bag of GraspTrial messages on /cassl/trials, trial k stamped (k + 1) ms; with close=False it is left
    unclosed, as a killed recorder leaves it."""
    from rclpy.serialization import serialize_message

    writer = BagWriter(path)
    writer.add_topic(TRIALS_TOPIC, "cassl_msgs/msg/GraspTrial")
    for trial in trials:
        writer.write(TRIALS_TOPIC, 1_000_000 * (trial.trial_id + 1), serialize_message(trial))
    if close:
        writer.close()
    else:
        writer.flush()
