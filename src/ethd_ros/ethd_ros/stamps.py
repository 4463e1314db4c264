"""Time stamps as integer nanoseconds, and the small geometry message helpers the nodes share."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Vector3


def to_ns(stamp: Time) -> int:
    """A builtin_interfaces/Time as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def from_ns(ns: int) -> Time:
    """Integer nanoseconds as builtin_interfaces/Time."""
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def point(x: float, y: float) -> Point:
    """A Point in the device plane."""
    return Point(x=float(x), y=float(y), z=0.0)


def vec(x: float, y: float) -> Vector3:
    """A Vector3 in the device plane."""
    return Vector3(x=float(x), y=float(y), z=0.0)


def step_stamp(k: int, dt: float) -> int:
    """Stamp (ns) of control step k: exact integer arithmetic, no float drift."""
    return k * int(round(dt * 1e9))
