"""The sensors' ray model, rays computed once per ring, against the model written out plainly."""

from __future__ import annotations

import math

import numpy as np

from ethd_device.ring_sensors import RingSensors


def _plain_distances(rs: RingSensors, finger_ring: tuple[float, float],
                     finger_radius: float) -> np.ndarray:
    """The model as first written: every sensor's five rays from its angle, every call."""
    fx, fy = finger_ring
    out = np.full(rs.count, math.inf)
    half = 0.5 * rs.fov
    r2 = finger_radius * finger_radius
    for i, th in enumerate(rs.angles):
        sx, sy = rs.ring_radius * math.cos(th), rs.ring_radius * math.sin(th)
        best = math.inf
        for off in (0.0, -0.5 * half, 0.5 * half, -half, half):
            ux, uy = -math.cos(th + off), -math.sin(th + off)
            wx, wy = sx - fx, sy - fy
            b = wx * ux + wy * uy
            disc = b * b - (wx * wx + wy * wy - r2)
            if disc < 0:
                continue
            t = -b - math.sqrt(disc)
            if t < 0:
                t = 0.0 if (wx * wx + wy * wy) < r2 else -b + math.sqrt(disc)
            if 0 <= t < best:
                best = t
            if off == 0.0 and best < math.inf:
                break
        out[i] = best if best <= rs.max_range else math.inf
    return out


def test_distances_are_the_plain_model_bit_for_bit():
    rng = np.random.default_rng(5)
    seen = 0
    for count, fov in ((16, math.radians(20.0)), (12, math.radians(35.0)), (16, 0.0)):
        rs = RingSensors(count=count, fov=fov)
        for _ in range(3000):
            f = tuple(float(v) for v in rng.uniform(-0.012, 0.012, 2))
            r = float(rng.uniform(0.002, 0.012))
            got, want = rs.distances(f, r), _plain_distances(rs, f, r)
            assert got.dtype == want.dtype and got.tobytes() == want.tobytes()
            seen += int(np.isfinite(got).sum())
    assert seen > 10000   # most draws see the finger: the rays were exercised
