"""
The finger estimator: raw proximity counts -> finger centre (ring and base frames) at 1 kHz.

Pipeline per scan: counts -> finger centre in the ring frame -> base frame by adding the ring
centre X_r/0 (forward kinematics of the joint angles at the scan) -> Kalman predict to the
scan's step and update -> a :class:`FingerSnapshot`, the state the estimator node publishes
(300 Hz). Per control tick: :func:`finger_at` extrapolates the last snapshot to the tick
(:func:`~ethd_estimator.kalman.extrapolate`), in the controller (1 kHz) and in the headless
runner alike.

Centre methods (``method``, and for the circle fit ``circle_model``):

- ``circle_fit`` / ``sensors`` (the default): the finger disc fitted through the sensors' own
  model (:mod:`ethd_estimator.sensor_model`, :mod:`ethd_estimator.disc_fit`): each reading on
  the ray it is read along (the axis, else the nearest off-axis ray of the field of view),
  weighted by its noise, saturated sensors (counts within 5 sigma of 65535, which a covered
  sensor gives) as one-sided constraints d <= d_band, no-return sensors as rays that must miss;
  against the ring, the finger radius learned clear of it as a prior. With the finger against
  the ring, touching or pressed 1-2 mm, it holds 0.13 mm (7.5 and 10 mm fingers; a 5 mm
  finger: 0.34-0.42 mm touching, 0.8 mm pressed 2 mm); clear of the ring it is the most
  precise of the three (``test_estimator_in_contact``, ``test_disc_fit``). Per
  scan it costs about a seventh of the points fit (``python scripts/bench_estimator.py``).
- ``circle_fit`` / ``points``: least-squares circle through the contour points on the sensor
  axes, p_i = (R_r - d_i) e_i, saturated sensors clamped to the saturation distance (the
  default before; kept as the baseline). Pressed 2 mm it is biased ~1 mm towards the ring
  centre (the covered sensors' points are 0.5 mm inside the ring).
- ``polygon``: the paper's centre of the polygon of the same points; biased like the points
  fit, more (touching: 0.29 / 0.25 mm for 7.5 / 10 mm fingers, pressed 2 mm: -1.1 / -1.2 mm).

Kalman frame (``frame``): ``base`` (default) filters X_f/0 = X_r/0(scan) + X_f/r(scan) and
reports it, extrapolated; ``ring`` (the paper's) filters the sensors' own measurement X_f/r,
extrapolates it, and reports X_f/0 = X_r/0(now) + X_f/r(extrapolated) with the velocity
V_f/r + V_r(now): the ring's own motion since the scan then reaches the estimate only through
the next scans (300 Hz, delayed), as on the paper's hardware. ``ring_x``/``ring_y`` of the
estimate are then the extrapolated X_f/r (with ``base``: the last scan's).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from ethd_device.device import CONTROL_RATE, RING_RADIUS, SENSOR_COUNT
from ethd_device.ring_sensors import COUNT_MAX, CountModel
from ethd_estimator.centre import CentreEstimate, circle_fit, contour_points, polygon_centre
from ethd_estimator.disc_fit import DiscFitSettings, DiscFitter
from ethd_estimator.kalman import FingerKalman, extrapolate
from ethd_estimator.sensor_model import ReadingModel, RingGeometry, RingOptics

METHODS = ('polygon', 'circle_fit')
#: what the circle fit fits: the disc through the sensors' model, or a circle through points
CIRCLE_MODELS = ('sensors', 'points')
#: frames the Kalman filter runs in
FRAMES = ('base', 'ring')


@dataclass(frozen=True)
class EstimatorConfig:
    """Settings of the estimator."""

    method: str = 'circle_fit'      # 'circle_fit' (default) or 'polygon' (the paper's)
    circle_model: str = 'sensors'   # circle_fit through the sensors' model, or 'points'
    ring_radius: float = RING_RADIUS
    dt: float = 1.0 / CONTROL_RATE  # s
    accel_std: float = 10.0         # m/s^2, Kalman process noise
    meas_std: float = 1.5e-4        # m, Kalman measurement noise
    min_sensors: int = 5            # fewer usable sensors: scan rejected
    calibration: CountModel = CountModel()
    sensor_count: int = SENSOR_COUNT  # sensors on the ring (the sim's and the ring driver's too)
    frame: str = 'base'             # Kalman frame: 'base' (X_f/0) or 'ring' (X_f/r, the paper's)
    # the sensors' field of view, range, saturation band (circle_model 'sensors'); like
    # calibration, not a node parameter nor a scenario key: the node uses the defaults
    optics: RingOptics = RingOptics()
    disc: DiscFitSettings = DiscFitSettings()  # iterations, learned-radius prior (likewise)

    def __post_init__(self) -> None:
        """Validate."""
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got '{self.method}'")
        if self.circle_model not in CIRCLE_MODELS:
            raise ValueError(f"circle_model must be one of {CIRCLE_MODELS}, "
                             f"got '{self.circle_model}'")
        if self.frame not in FRAMES:
            raise ValueError(f"frame must be one of {FRAMES}, got '{self.frame}'")
        if self.min_sensors < 3:
            raise ValueError('min_sensors must be >= 3')
        if self.min_sensors > self.sensor_count:
            raise ValueError(f'min_sensors must be <= sensor_count ({self.sensor_count})')


class Scan(NamedTuple):
    """One proximity scan with the ring pose at its sampling time."""

    counts: np.ndarray                    # raw counts per sensor
    angles: np.ndarray                    # rad, sensor angles
    ring_position: tuple[float, float]    # m, X_r/0 at the scan
    stamp: float                          # s, sampling time


class FingerEstimate(NamedTuple):
    """Output of one control tick."""

    valid: bool
    ring_x: float      # m, finger centre in the ring frame (last scan; frame 'ring': extrapolated)
    ring_y: float
    x: float           # m, finger centre in the base frame (extrapolated)
    y: float
    vx: float          # m/s
    vy: float
    radius: float      # m, NaN unless circle fit
    age: float         # s, age of the last measurement
    used: int          # sensors used by the last scan
    residual: float = math.nan  # m, RMS residual of the last scan's circle fit (NaN: none)


class FingerSnapshot(NamedTuple):
    """The Kalman state after one scan: what the estimator publishes (``ethd/finger``)."""

    stamp: float       # s, time the state is valid for (the scan's delivery step)
    valid: bool        # False: no measurement yet (the numbers below NaN)
    frame: str         # 'base': (x, y, vx, vy) is X_f/0, V_f; 'ring': X_f/r, V_f/r
    x: float           # m, the filter's position, its frame
    y: float
    vx: float          # m/s, the filter's velocity, its frame
    vy: float
    meas_x: float      # m, the last measurement, ring frame
    meas_y: float
    radius: float      # m, NaN unless circle fit
    used: int          # sensors used by the last scan
    residual: float    # m, RMS residual of the last scan's circle fit (NaN: none)
    meas_time: float   # s, sampling time of the last measurement (-inf: none)
    ring: tuple[float, float] = (math.nan, math.nan)  # m, X_r/0 at the scan (encoders)
    covariance: tuple[float, ...] = (math.nan,) * 16   # P of the state, row-major


def finger_at(snap: FingerSnapshot | None, now: float,
              ring: tuple[float, float] = (math.nan, math.nan),
              ring_vel: tuple[float, float] = (math.nan, math.nan)) -> FingerEstimate:
    """
    The finger estimate at control time ``now`` from the last snapshot (the one function).

    The position is the snapshot's extrapolated by its velocity over ``now - stamp``; in frame
    'ring' the ring's pose and velocity at ``now`` (encoders) are added: X_f/0 = X_r/0(now) +
    X_f/r(extrapolated), V_f = V_r(now) + V_f/r.

    :param snap: the latest snapshot (None: none yet, an invalid estimate).
    :param ring: X_r/0 at ``now``, m (frame 'ring' only).
    :param ring_vel: V_r at ``now``, m/s (frame 'ring' only).
    """
    if snap is None or not snap.valid:
        nan = math.nan
        return FingerEstimate(False, nan, nan, nan, nan, nan, nan,
                              snap.radius if snap is not None else nan,
                              math.inf, snap.used if snap is not None else 0,
                              snap.residual if snap is not None else nan)
    x, y = extrapolate(snap.x, snap.y, snap.vx, snap.vy, now - snap.stamp)
    age = now - snap.meas_time
    if snap.frame == 'ring':
        (rx, ry), (rvx, rvy) = ring, ring_vel
        return FingerEstimate(True, x, y, rx + x, ry + y, rvx + snap.vx, rvy + snap.vy,
                              snap.radius, age, snap.used, snap.residual)
    return FingerEstimate(True, snap.meas_x, snap.meas_y, x, y, snap.vx, snap.vy, snap.radius,
                          age, snap.used, snap.residual)


class FingerEstimator:
    """
    Stateful estimator: :meth:`update` per scan gives the snapshot to publish.

    :meth:`tick` is the same per control tick (a scan or none), with the snapshot extrapolated
    to the tick (:func:`finger_at`), for callers that run the whole loop in one place.
    """

    def __init__(self, config: EstimatorConfig | None = None) -> None:
        """Create the estimator."""
        self.config = config or EstimatorConfig()
        c = self.config
        self.kalman = FingerKalman(c.dt, c.accel_std, c.meas_std)
        self._last: CentreEstimate = CentreEstimate(math.nan, math.nan, math.nan, 0)
        self._ring_now = (math.nan, math.nan)
        self._ring_vel = (0.0, 0.0)
        self.rejected_scans = 0
        self._reading = ReadingModel(c.calibration, c.optics)
        self._geometry: RingGeometry | None = None
        self.disc_fitter = DiscFitter(c.disc)
        self._t: float | None = None      # s, the filter's time
        self.snapshot: FingerSnapshot | None = None  # the last update's

    def distances(self, counts: np.ndarray) -> np.ndarray:
        """Calibrated distances (m): NaN for no return, saturation distance if saturated."""
        d = self._reading.distances(counts)
        d[np.asarray(counts) >= COUNT_MAX] = self.config.calibration.saturation_distance
        return d

    def geometry(self, angles: np.ndarray) -> RingGeometry:
        """The sensors' model for ``angles`` (kept while the angles stay the same)."""
        g = self._geometry
        if g is None or not g.matches(angles):
            g = self._geometry = RingGeometry(angles, self.config.ring_radius,
                                              self.config.optics)
        return g

    def centre(self, counts: np.ndarray, angles: np.ndarray) -> CentreEstimate:
        """Finger centre in the ring frame from one scan."""
        c = self.config
        if c.method == 'circle_fit' and c.circle_model == 'sensors':
            rd = self._reading.read(counts)
            if rd.used < c.min_sensors:
                return CentreEstimate(math.nan, math.nan, math.nan, rd.used)
            return self.disc_fitter.fit(rd, self.geometry(angles))
        pts = contour_points(np.asarray(angles, float), self.distances(counts), c.ring_radius)
        if len(pts) < c.min_sensors:
            return CentreEstimate(math.nan, math.nan, math.nan, len(pts))
        if c.method == 'circle_fit':
            return circle_fit(pts)
        return polygon_centre(pts)

    def add_scan(self, counts: np.ndarray, angles: np.ndarray,
                 ring_position: tuple[float, float], stamp: float) -> bool:
        """
        Fuse one scan.

        :param ring_position: ring centre X_r/0 at the scan, base frame, m.
        :param stamp: time the scan was sampled, s.
        :return: False when the scan was rejected (not one count and one angle per sensor of
            the ring, too few usable sensors, NaN).
        """
        n = self.config.sensor_count
        if len(counts) != n or len(angles) != n:
            self.rejected_scans += 1
            return False
        est = self.centre(counts, angles)
        rx, ry = (0.0, 0.0) if self.config.frame == 'ring' else ring_position
        bx, by = rx + est.x, ry + est.y
        if not (math.isfinite(bx) and math.isfinite(by)):
            self.rejected_scans += 1
            return False
        self._last = est
        self.kalman.update(bx, by, stamp)
        return True

    def set_ring(self, ring: tuple[float, float], ring_vel: tuple[float, float]) -> None:
        """
        The ring's pose and velocity at this tick (frame 'ring': they make X_f/0 of X_f/r).

        :param ring: X_r/0 now (forward kinematics of the encoder angles), m.
        :param ring_vel: V_r now (J q-dot of the drive's velocities), m/s.
        """
        self._ring_now, self._ring_vel = ring, ring_vel

    def advance(self, t: float) -> None:
        """Predict the filter to control time ``t`` (s), in whole control periods."""
        if self._t is not None and self.kalman.initialised:
            self.kalman.predict(int(round((t - self._t) / self.config.dt)))
        self._t = t

    def update(self, t: float, scan: Scan | None,
               ring: tuple[float, float] = (math.nan, math.nan)) -> FingerSnapshot:
        """
        Advance to the scan's step ``t`` (s), fuse ``scan``, and return the state.

        :param scan: the scan delivered at ``t`` (None or rejected: the state predicted).
        :param ring: X_r/0 at the scan (default: the scan's ``ring_position``).
        """
        self.advance(t)
        if scan is not None:
            self.add_scan(scan.counts, scan.angles, scan.ring_position, scan.stamp)
            ring = scan.ring_position
        x, y, vx, vy = self.kalman.state()
        last = self._last
        self.snapshot = FingerSnapshot(
            t, self.kalman.initialised, self.config.frame, x, y, vx, vy, last.x, last.y,
            last.radius, last.used, last.residual, self.kalman.last_measurement_time,
            (float(ring[0]), float(ring[1])), self.kalman.covariance())
        return self.snapshot

    def tick(self, now: float, scan: Scan | None = None) -> FingerEstimate:
        """
        One control tick: fuse ``scan`` if one was delivered, report the estimate at ``now``.

        :param now: control time of this tick, s.
        """
        if scan is not None:
            self.update(now, scan)
        return finger_at(self.snapshot, now, self._ring_now, self._ring_vel)
