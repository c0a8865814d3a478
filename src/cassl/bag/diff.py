"""Two runs' trials compared field by field (`cassl bag diff A B`), matched by trial id: every GraspTrial field
but the wall-clock durations (also those quoted in failure_detail: a number followed by " s"), the stamps
(sim time, which runs on from the launch), the session and the robot that ran it. The check that a change to
the code leaves what trials do as it was."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from cassl.bag.trials import check_bags, read_errors, trial_messages

IGNORED = {"session", "robot", "header.stamp", "object_crop.header.stamp", "perception_time", "policy_time",
           "planning_time", "execution_time", "total_time"}
SECONDS = re.compile(r"\d+(\.\d+)? s\b")  # a duration quoted in a failure's text


def flatten(msg, prefix: str = "") -> Iterator[tuple[str, object]]:
    """(dotted field name, value) of a rosbags message, nested messages flattened, arrays as tuples."""
    for name in getattr(msg, "__dataclass_fields__", {}):
        if name == "__msgtype__":
            continue
        value, key = getattr(msg, name), f"{prefix}{name}"
        if hasattr(value, "__dataclass_fields__"):
            yield from flatten(value, key + ".")
        elif isinstance(value, list) and value and hasattr(value[0], "__dataclass_fields__"):
            for i, item in enumerate(value):
                yield from flatten(item, f"{key}[{i}].")
        elif isinstance(value, (np.ndarray, list)):
            yield key, tuple(np.asarray(value).ravel().tolist())
        else:
            yield key, value


def trials_by_id(bags: list[Path]) -> dict[int, dict[str, object]]:
    """The compared fields of every trial in the bags, by trial id."""
    check_bags(bags)
    out = {}
    with read_errors(bags):
        for msg, _ in trial_messages(bags):
            fields = {k: v for k, v in flatten(msg) if not any(k == i or k.startswith(i + ".") for i in IGNORED)}
            fields["failure_detail"] = SECONDS.sub("_ s", fields["failure_detail"])
            out[msg.trial_id] = fields
    return out


def diff_trials(a: list[Path], b: list[Path]) -> list[str]:
    """One line per trial id in only one run and per field that differs; empty when the runs agree."""
    left, right = trials_by_id(a), trials_by_id(b)
    lines = [f"trial {t}: only in {'A' if t in left else 'B'}" for t in sorted(left.keys() ^ right.keys())]
    for t in sorted(left.keys() & right.keys()):
        for key in sorted(left[t].keys() | right[t].keys()):
            x, y = left[t].get(key), right[t].get(key)
            if x != y:
                lines.append(f"trial {t}: {key}: {_short(x)} != {_short(y)}")
    return lines


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
