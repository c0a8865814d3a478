"""Seconds <-> builtin_interfaces Time and Duration, exactly (integer nanoseconds, no lost carry)."""

from __future__ import annotations

from builtin_interfaces.msg import Duration, Time


def _split(seconds: float) -> tuple[int, int]:
    ns = int(round(seconds * 1e9))
    return ns // 10**9, ns % 10**9


def time_msg(seconds: float) -> Time:
    sec, nanosec = _split(seconds)
    return Time(sec=sec, nanosec=nanosec)


def duration_msg(seconds: float) -> Duration:
    sec, nanosec = _split(seconds)
    return Duration(sec=sec, nanosec=nanosec)


def to_seconds(t: Time | Duration) -> float:
    """A Time's or Duration's value in seconds."""
    return t.sec + t.nanosec * 1e-9
