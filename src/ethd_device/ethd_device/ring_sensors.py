"""
The ring's IR proximity sensors: layout, ray model, VCNL4000-like counts and calibration.

Each sensor sits on the ring's inner surface (radius R_r) at angle theta_i and looks towards
the ring centre through a diaphragm that limits its field of view. It measures the distance
along its view to the finger's surface (a disc of the true finger radius). The reading is a
raw count following an inverse-square law, counts = background + gain / (d + offset)^2, with
noise proportional to the signal, quantised to integers and saturated at 65535. Nothing seen
within range gives the background level.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
import math

import numpy as np

from ethd_device.device import RING_RADIUS, SENSOR_COUNT, SENSOR_RATE

COUNT_MAX = 65535


def sensor_angles(count: int = SENSOR_COUNT) -> np.ndarray:
    """Angles of evenly spaced sensors, rad, ring frame, from +x counter-clockwise."""
    return 2.0 * math.pi * np.arange(count) / count


@dataclass(frozen=True)
class CountModel:
    """VCNL4000-like distance-to-counts law: c = background + gain / (d + offset)^2."""

    gain: float = 0.41            # counts.m^2 (saturates at d of about 0.5 mm)
    offset: float = 0.002         # m, optical offset behind the diaphragm
    background: float = 300.0     # counts with nothing in view (ambient, crosstalk)
    noise_rel: float = 0.02       # relative noise (1 sigma) on the signal part
    noise_abs: float = 10.0       # counts, additive noise (1 sigma)

    def counts(self, distance: float) -> float:
        """Noise-free counts for a distance (m); inf distance gives the background."""
        if not math.isfinite(distance):
            return self.background
        d = max(distance, 0.0)
        return min(self.background + self.gain / (d + self.offset) ** 2, float(COUNT_MAX))

    def distance(self, counts: float, floor: float = 60.0) -> float:
        """
        Inverse law: distance (m) for a count.

        :param floor: counts above background below which nothing is considered seen.
        :return: NaN when nothing is seen or counts are invalid (0).
        """
        signal = counts - self.background
        if counts <= 0 or signal < floor or not math.isfinite(counts):
            return math.nan
        return max(math.sqrt(self.gain / signal) - self.offset, 0.0)

    @property
    def saturation_distance(self) -> float:
        """Distance below which the sensor saturates, m."""
        return max(math.sqrt(self.gain / (COUNT_MAX - self.background)) - self.offset, 0.0)


def fit_count_model(distances: np.ndarray, counts: np.ndarray,
                    background: float | None = None) -> CountModel:
    """
    Fit gain, offset (and background) of the count law to calibration samples.

    Uses the linearisation 1/sqrt(c - b) = (d + offset)/sqrt(gain), a line in d, with the
    background found by a 1-D search when not given. Saturated samples are ignored.

    :param distances: m, known distances.
    :param counts: raw counts measured at those distances.
    """
    d = np.asarray(distances, dtype=float)
    c = np.asarray(counts, dtype=float)
    keep = (c < COUNT_MAX) & np.isfinite(c) & np.isfinite(d)
    d, c = d[keep], c[keep]
    if d.size < 3:
        raise ValueError('need at least 3 unsaturated calibration samples')

    def line_fit(b: float) -> tuple[float, float, float]:
        s = c - b
        if np.any(s <= 0):
            return math.inf, 0.0, 0.0
        y = 1.0 / np.sqrt(s)
        slope, icpt = np.polyfit(d, y, 1)
        resid = float(np.sum((y - (slope * d + icpt)) ** 2))
        return resid, slope, icpt

    if background is None:
        lo, hi = 0.0, float(np.min(c)) - 1e-6
        grid = np.linspace(lo, hi, 200)
        best = min(grid, key=lambda b: line_fit(b)[0])
        background = float(best)
    _, slope, icpt = line_fit(background)
    gain = 1.0 / slope ** 2
    return CountModel(gain=gain, offset=icpt / slope, background=background)


@dataclass(frozen=True)
class RingSensors:
    """Geometry and optics of the sensor ring."""

    ring_radius: float = RING_RADIUS
    count: int = SENSOR_COUNT
    fov: float = math.radians(20.0)   # full field-of-view angle of each diaphragm, rad
    max_range: float = 0.03           # m, beyond this nothing is seen
    model: CountModel = CountModel()

    @property
    def angles(self) -> np.ndarray:
        """Sensor angles, rad."""
        return sensor_angles(self.count)

    def distances(self, finger_ring: tuple[float, float], finger_radius: float) -> np.ndarray:
        """
        True distances seen by each sensor to a finger disc.

        :param finger_ring: finger centre in the ring frame, m.
        :return: m per sensor; inf where the finger is not in view.
        """
        return np.array(self._distances(finger_ring, finger_radius))

    def _distances(self, finger_ring: tuple[float, float], finger_radius: float
                   ) -> list[float]:
        """:meth:`distances` as a list of floats (what :meth:`read` counts from)."""
        fx, fy = finger_ring
        r2 = finger_radius * finger_radius
        max_range, inf, sqrt = self.max_range, math.inf, math.sqrt
        out = []
        for sx, sy, views in self._views:
            best = inf
            # |s + t u - f|^2 = r^2
            wx, wy = sx - fx, sy - fy
            w2 = wx * wx + wy * wy
            c = w2 - r2
            for ux, uy, central in views:
                b = wx * ux + wy * uy
                disc = b * b - c
                if disc < 0:
                    continue
                t = -b - sqrt(disc)
                if t < 0:
                    t = 0.0 if w2 < r2 else -b + sqrt(disc)
                if 0 <= t < best:
                    best = t
                if central and best < inf:
                    break
            out.append(best if best <= max_range else inf)
        return out

    @cached_property
    def _views(self) -> tuple[tuple[float, float, tuple[tuple[float, float, bool], ...]], ...]:
        """
        Per sensor: its position (x, y) and its five rays (ux, uy, central), m and unit.

        The central ray first, then the two at a quarter and the two at half the field of
        view; :meth:`distances` stops at the central ray when it hits. Computed once per ring
        (the sensors do not move on it).
        """
        half = 0.5 * self.fov
        views = []
        for th in self.angles:
            rays = tuple((-math.cos(th + off), -math.sin(th + off), off == 0.0)
                         for off in (0.0, -0.5 * half, 0.5 * half, -half, half))
            views.append((self.ring_radius * math.cos(th), self.ring_radius * math.sin(th),
                          rays))
        return tuple(views)

    def read(self, finger_ring: tuple[float, float], finger_radius: float,
             rng: np.random.Generator | None, noise_scale: float = 1.0) -> np.ndarray:
        """
        Raw counts of every sensor (uint16), with noise when ``rng`` is given.

        :param finger_ring: finger centre in the ring frame, m.
        :param noise_scale: multiplies the noise model's standard deviation (1: the model's).
        """
        m = self.model
        clean = np.array([m.counts(x) for x in self._distances(finger_ring, finger_radius)])
        if rng is not None:
            sig = clean - m.background
            clean = clean + rng.normal(0.0, noise_scale, self.count) * (
                m.noise_rel * sig + m.noise_abs)
        return np.clip(np.rint(clean), 1, COUNT_MAX).astype(np.uint16)


def latency_ticks(latency: float, control_rate: float) -> int:
    """
    A sensing latency in whole control ticks (a scan sampled at tick k is delivered at k + L).

    :param latency: s from sampling to delivery (>= 0).
    :param control_rate: Hz.
    """
    return max(0, int(round(latency * control_rate)))


def scan_due(k: int, control_rate: float, sensor_rate: float = SENSOR_RATE) -> bool:
    """True when control tick k is the first tick at or after a sensor sampling instant."""
    ratio = sensor_rate / control_rate
    return k == 0 or math.floor(k * ratio + 1e-9) != math.floor((k - 1) * ratio + 1e-9)
