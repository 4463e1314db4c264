"""
Joint arrays read by name: a sensor_msgs/JointState's values of the device's two joints.

A JointState's arrays are parallel to its ``name`` array; a node that took them by position
would read swapped or renamed joints as the device's (the ring then computed somewhere else,
the torque applied to the other motor). Every node reads them through :func:`by_name`, which
maps the names to the device's joints and refuses, with the reason, a message whose names are
missing, unknown, repeated, or not as many as its values. Pure: no rclpy.
"""

from __future__ import annotations

from collections.abc import Sequence
import math
from typing import NamedTuple

#: The device's joints, in the order the cores use (joint 1: the left motor, joint 2: right).
JOINT_NAMES = ('joint1', 'joint2')
NAN2 = (math.nan, math.nan)


class Joints(NamedTuple):
    """The device's joints' values of one message, or why there are none."""

    position: tuple[float, float]   # NaN where refused or absent
    velocity: tuple[float, float]
    effort: tuple[float, float]
    reason: str                     # '' when the names are the device's


def _pick(values: Sequence[float], index: tuple[int, int]) -> tuple[float, float]:
    return float(values[index[0]]), float(values[index[1]])


def by_name(names: Sequence[str], position: Sequence[float] = (),
            velocity: Sequence[float] = (), effort: Sequence[float] = (),
            expected: tuple[str, str] = JOINT_NAMES) -> Joints:
    """
    The device's joints' values of a JointState's arrays, taken by name.

    An empty array gives NaN values (a torque command carries no position); a non-empty one
    must have one value per name.

    :return: the values in :data:`JOINT_NAMES` order, or NaN and the reason.
    """
    names = tuple(str(n) for n in names)
    if names == expected:  # the common case: the device's names in its order
        index = (0, 1)
    else:
        unknown = [n for n in names if n not in expected]
        missing = [n for n in expected if n not in names]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if unknown or missing or repeated:
            why = '; '.join(part for part in (
                f"unknown {', '.join(unknown)}" if unknown else '',
                f"missing {', '.join(missing)}" if missing else '',
                f"repeated {', '.join(repeated)}" if repeated else '') if part)
            return Joints(NAN2, NAN2, NAN2, f"joint names {list(names)}: {why} (expected "
                          f"{', '.join(expected)})")
        index = (names.index(expected[0]), names.index(expected[1]))
    out = []
    for field, values in (('position', position), ('velocity', velocity), ('effort', effort)):
        if len(values) == 0:
            out.append(NAN2)
        elif len(values) != len(names):
            return Joints(NAN2, NAN2, NAN2, f'{len(values)} {field} values for '
                          f'{len(names)} joint names')
        else:
            out.append(_pick(values, index))
    return Joints(out[0], out[1], out[2], '')
