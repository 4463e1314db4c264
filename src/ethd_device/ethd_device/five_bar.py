"""
Planar five-bar kinematics: forward and inverse kinematics and the Jacobian J(q).

Two actuated base joints at A1 = (-a/2, 0) and A2 = (+a/2, 0) of the ``base`` frame (x right,
y up). Joint angle q_i is the angle of proximal link i from +x, counter-clockwise. The distal
links meet at the end-effector P (the ring centre), taken above the elbows ("elbows out,
end-effector up" working mode). Pure floats for speed in the 1 kHz loop; numpy wrappers for
convenience.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np

from ethd_device.errors import KinematicsError


@dataclass(frozen=True)
class FiveBarGeometry:
    """Link lengths of the five-bar, m."""

    base: float = 0.15      # distance between the two actuated joints
    proximal: float = 0.25  # A_i -> elbow B_i
    distal: float = 0.30    # elbow B_i -> end-effector P


def _arms(geom: FiveBarGeometry, q1: float, q2: float
          ) -> tuple[float, float, float, float, float, float]:
    """Elbows B1, B2 and l1 cos q_i: (b1x, b1y, b2x, b2y, l1 cos q1, l1 cos q2)."""
    h = 0.5 * geom.base
    l1 = geom.proximal
    c1, c2 = l1 * math.cos(q1), l1 * math.cos(q2)
    return (-h + c1, l1 * math.sin(q1), h + c2, l1 * math.sin(q2), c1, c2)


def elbows(geom: FiveBarGeometry, q1: float, q2: float) -> tuple[float, float, float, float]:
    """
    Elbow positions B1, B2 for joint angles q1, q2.

    :return: (b1x, b1y, b2x, b2y), m.
    """
    return _arms(geom, q1, q2)[:4]


def _close(geom: FiveBarGeometry, q1: float, q2: float, arms: tuple) -> tuple[float, float]:
    """End-effector P where the distal links from the elbows meet."""
    b1x, b1y, b2x, b2y = arms[:4]
    dx, dy = b2x - b1x, b2y - b1y
    c2 = dx * dx + dy * dy
    h2 = geom.distal * geom.distal - 0.25 * c2
    if h2 <= 0.0 or c2 <= 0.0:
        raise KinematicsError(f'five-bar cannot close at q=({q1:.4f}, {q2:.4f}) rad')
    c = math.sqrt(c2)
    h = math.sqrt(h2)
    return (0.5 * (b1x + b2x) - h * dy / c, 0.5 * (b1y + b2y) + h * dx / c)


def _jac(q1: float, q2: float, p: tuple[float, float],
         arms: tuple) -> tuple[float, float, float, float]:
    """J from the closure constraints |P - B_i|^2 = L2^2: (P - B_i)^T (dP - dB_i) = 0."""
    px, py = p
    b1x, b1y, b2x, b2y, c1, c2 = arms
    a11, a12 = px - b1x, py - b1y
    a21, a22 = px - b2x, py - b2y
    # dB_i/dq_i = l1 (-sin q_i, cos q_i) = (-b_iy, l1 cos q_i)
    s1 = a11 * (-b1y) + a12 * c1
    s2 = a21 * (-b2y) + a22 * c2
    det = a11 * a22 - a12 * a21
    if abs(det) < 1e-12:
        raise KinematicsError(f'five-bar singular at q=({q1:.4f}, {q2:.4f}) rad')
    # J = A^-1 diag(s1, s2), A = [[a11, a12], [a21, a22]]
    inv = 1.0 / det
    return (a22 * inv * s1, -a12 * inv * s2, -a21 * inv * s1, a11 * inv * s2)


def fk(geom: FiveBarGeometry, q1: float, q2: float) -> tuple[float, float]:
    """
    Forward kinematics: ring centre P for joint angles (rad).

    :return: (x, y), m, base frame.
    :raises KinematicsError: when the distal links cannot meet (singular or unreachable).
    """
    return _close(geom, q1, q2, _arms(geom, q1, q2))


def ring_position(geom: FiveBarGeometry, q: Sequence[float]) -> tuple[float, float]:
    """
    Forward kinematics of a joint-state reading that may be bad: NaN for NaN.

    :param q: joint angles (rad); fewer than two, NaN/inf or an unreachable pose give (NaN, NaN).
    """
    if len(q) < 2 or not (math.isfinite(q[0]) and math.isfinite(q[1])):
        return (math.nan, math.nan)
    try:
        return fk(geom, q[0], q[1])
    except KinematicsError:
        return (math.nan, math.nan)


def ring_position_at(geom: FiveBarGeometry, q: Sequence[float], dq: Sequence[float],
                     ahead: float) -> tuple[float, float]:
    """
    The ring centre ``ahead`` s after a joint-state reading, at its joint velocities.

    Forward kinematics of ``q + dq * ahead`` (the joints moving at constant speed: exact for
    that motion, off by half the joint acceleration times ``ahead`` squared otherwise). With
    ``ahead`` 0, or velocities missing or not finite, the reading's own pose
    (:func:`ring_position`).

    :param ahead: s from the reading's stamp to the time wanted (negative: before it).
    """
    if ahead == 0.0 or len(dq) < 2 or not (math.isfinite(dq[0]) and math.isfinite(dq[1])) \
            or len(q) < 2 or not math.isfinite(ahead):
        return ring_position(geom, q)
    return ring_position(geom, (q[0] + dq[0] * ahead, q[1] + dq[1] * ahead))


def jacobian(geom: FiveBarGeometry, q1: float, q2: float,
             p: tuple[float, float] | None = None) -> tuple[float, float, float, float]:
    """
    Jacobian J(q) with dP = J dq, row-major (j11, j12, j21, j22).

    :param p: the end-effector position if already known (saves one FK).
    :raises KinematicsError: at a singularity.
    """
    arms = _arms(geom, q1, q2)
    return _jac(q1, q2, _close(geom, q1, q2, arms) if p is None else p, arms)


def fk_jacobian(geom: FiveBarGeometry, q1: float, q2: float
                ) -> tuple[tuple[float, float], tuple[float, float, float, float]]:
    """
    P and J(q) together, sharing the elbow computation (the 1 kHz loop needs both).

    The operations of :func:`_arms`, :func:`_close` and :func:`_jac` in one body, in the same
    order (the same floats: :func:`fk_jacobian_reference` is the three calls, and a test
    holds them equal); the sim calls it five times a tick, the runner and the controller once.

    :raises KinematicsError: unreachable or singular.
    """
    h = 0.5 * geom.base
    l1 = geom.proximal
    c1, c2 = l1 * math.cos(q1), l1 * math.cos(q2)
    b1x, b1y, b2x, b2y = -h + c1, l1 * math.sin(q1), h + c2, l1 * math.sin(q2)
    dx, dy = b2x - b1x, b2y - b1y
    cc = dx * dx + dy * dy
    l2 = geom.distal
    h2 = l2 * l2 - 0.25 * cc
    if h2 <= 0.0 or cc <= 0.0:
        raise KinematicsError(f'five-bar cannot close at q=({q1:.4f}, {q2:.4f}) rad')
    c = math.sqrt(cc)
    hh = math.sqrt(h2)
    px, py = 0.5 * (b1x + b2x) - hh * dy / c, 0.5 * (b1y + b2y) + hh * dx / c
    a11, a12 = px - b1x, py - b1y
    a21, a22 = px - b2x, py - b2y
    s1 = a11 * (-b1y) + a12 * c1
    s2 = a21 * (-b2y) + a22 * c2
    det = a11 * a22 - a12 * a21
    if abs(det) < 1e-12:
        raise KinematicsError(f'five-bar singular at q=({q1:.4f}, {q2:.4f}) rad')
    inv = 1.0 / det
    return (px, py), (a22 * inv * s1, -a12 * inv * s2, -a21 * inv * s1, a11 * inv * s2)


def fk_jacobian_reference(geom: FiveBarGeometry, q1: float, q2: float
                          ) -> tuple[tuple[float, float], tuple[float, float, float, float]]:
    """:func:`fk_jacobian` as the three steps it inlines (the reference its test holds)."""
    arms = _arms(geom, q1, q2)
    p = _close(geom, q1, q2, arms)
    return p, _jac(q1, q2, p, arms)


def ik(geom: FiveBarGeometry, x: float, y: float) -> tuple[float, float]:
    """
    Inverse kinematics in the working mode of :func:`fk`.

    :return: (q1, q2), rad.
    :raises KinematicsError: when P is out of reach.
    """
    h = 0.5 * geom.base
    l1, l2 = geom.proximal, geom.distal
    out = []
    for ax, sign in ((-h, 1.0), (h, -1.0)):
        rx, ry = x - ax, y
        r = math.hypot(rx, ry)
        cos_g = (l1 * l1 + r * r - l2 * l2) / (2.0 * l1 * r) if r > 0 else 2.0
        if not -1.0 <= cos_g <= 1.0:
            raise KinematicsError(f'point ({x:.4f}, {y:.4f}) m is out of reach')
        out.append(math.atan2(ry, rx) + sign * math.acos(cos_g))
    return out[0], out[1]


def jacobian_np(geom: FiveBarGeometry, q: np.ndarray) -> np.ndarray:
    """J(q) as a 2x2 array."""
    return np.array(jacobian(geom, float(q[0]), float(q[1]))).reshape(2, 2)


def cartesian_stiffness(geom: FiveBarGeometry, q: np.ndarray, k_joint: np.ndarray) -> np.ndarray:
    """
    Equivalent Cartesian stiffness K_x = J^-T K_t J^-1 of a joint stiffness K_t.

    :return: 2x2 array, N/m.
    """
    j_inv = np.linalg.inv(jacobian_np(geom, q))
    return j_inv.T @ k_joint @ j_inv
