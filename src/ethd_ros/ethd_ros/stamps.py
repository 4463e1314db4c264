"""Time stamps as integer nanoseconds (the nodes' rosbags-message helpers are in ``wire.py``)."""

from __future__ import annotations

from builtin_interfaces.msg import Time


def to_ns(stamp: Time) -> int:
    """A builtin_interfaces/Time as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def from_ns(ns: int) -> Time:
    """Integer nanoseconds as builtin_interfaces/Time."""
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def step_stamp(k: int, dt: float) -> int:
    """Stamp (ns) of control step k: exact integer arithmetic, no float drift."""
    return k * int(round(dt * 1e9))
