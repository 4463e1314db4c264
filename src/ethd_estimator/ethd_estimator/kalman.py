"""
Kalman extrapolation of the 300 Hz finger measurements to the 1 kHz control loop.

A constant-velocity model per axis (state x, y, vx, vy in the base frame, or the ring frame: see
``EstimatorConfig.frame``) driven by white-noise
acceleration (filterpy's discrete white-noise Q). ``predict(n)`` advances n control
periods in one step (the n-period transition F^n and process noise sum_i F^i Q F^iT, the same
filter as n one-period predicts), ``update`` runs when a new proximity measurement arrives.
The filter reports the age of the last measurement it used.

Between two measurements the state is extrapolated by :func:`extrapolate` (constant velocity),
in the loop that needs it: the controller at 1 kHz takes the state the estimator publishes per
scan and extrapolates it to each tick, and the headless runner calls the same function.
"""

from __future__ import annotations

import math

import numpy as np


def extrapolate(x: float, y: float, vx: float, vy: float, dt: float) -> tuple[float, float]:
    """
    The constant-velocity model's position ``dt`` s after the state (x, y, vx, vy).

    :param dt: s from the state's time to the time wanted (>= 0 in use).
    :return: (x, y), m.
    """
    return x + vx * dt, y + vy * dt


class FingerKalman:
    """Constant-velocity Kalman filter on the finger centre, base frame."""

    def __init__(self, dt: float = 1e-3, accel_std: float = 10.0,
                 meas_std: float = 1.5e-4) -> None:
        """
        Create the filter.

        :param dt: control period, s.
        :param accel_std: m/s^2, standard deviation of the finger's acceleration (process).
        :param meas_std: m, standard deviation of one centre measurement.
        """
        if dt <= 0 or accel_std <= 0 or meas_std <= 0:
            raise ValueError('dt, accel_std and meas_std must be > 0')
        # here, not at the top: filterpy loads scipy.stats (1.4 s), and the processes that
        # only take the module's types and extrapolate (the controller, the sim, every
        # ``ethd`` command through the scenario loader) never build a filter
        from filterpy.common import Q_discrete_white_noise
        from filterpy.kalman import KalmanFilter
        from scipy.linalg import block_diag
        self.dt = dt
        kf = KalmanFilter(dim_x=4, dim_z=2)
        kf.F = np.array([[1, 0, dt, 0], [0, 1, 0, dt], [0, 0, 1, 0], [0, 0, 0, 1]], float)
        kf.H = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], float)
        q1 = Q_discrete_white_noise(dim=2, dt=dt, var=accel_std ** 2)
        q = block_diag(q1, q1)
        kf.Q = q[[0, 2, 1, 3]][:, [0, 2, 1, 3]]  # reorder to (x, y, vx, vy)
        kf.R = np.eye(2) * meas_std ** 2
        self._kf = kf
        self._eye = np.eye(4)
        self._meas_std = meas_std
        self._steps: dict[int, tuple[np.ndarray, np.ndarray]] = {1: (kf.F, kf.Q)}
        self.initialised = False
        self.last_measurement_time = -math.inf

    def reset(self) -> None:
        """Forget all measurements."""
        self.initialised = False
        self.last_measurement_time = -math.inf

    def transition(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """
        F and Q of ``n`` control periods: F^n and sum_{i<n} F^i Q (F^i)^T (cached).

        One predict with them is n one-period predicts (in exact arithmetic; a few ulps apart
        in floating point), at the cost of one: the cost per scan does not grow with the
        periods between two scans (a late scan does not make the next one later).
        """
        got = self._steps.get(n)
        if got is None:
            f1, q1 = self._kf.F, self._kf.Q
            f, q = np.eye(4), np.zeros((4, 4))
            for _ in range(n):
                q = f1 @ q @ f1.T + q1
                f = f1 @ f
            got = self._steps[n] = (f, q)
        return got

    def predict(self, n: int = 1) -> None:
        """Advance ``n`` control periods (n >= 1; 0 or less: nothing)."""
        if self.initialised and n > 0:
            f, q = self.transition(n)
            kf = self._kf
            # filterpy's KalmanFilter.predict(F=f, Q=q): its products in its order (the same
            # floats; alpha is 1), without the copies of the prior that nothing here reads
            kf.x = np.dot(f, kf.x)
            kf.P = np.dot(np.dot(f, kf.P), f.T) + q

    def update(self, x: float, y: float, stamp: float) -> None:
        """
        Fuse a measurement (m, base frame) taken at ``stamp`` (s).

        It is fused as if taken at the filter's current time; the delay (under one sensor
        period plus transport) is not compensated, it is reported through :meth:`age`.
        """
        if not (math.isfinite(x) and math.isfinite(y)):
            return
        if not self.initialised:
            kf = self._kf
            kf.x = np.array([x, y, 0.0, 0.0])
            kf.P = np.diag([self._meas_std ** 2] * 2 + [0.1 ** 2] * 2)
            self.initialised = True
        else:
            # filterpy's KalmanFilter.update(z): its products in its order (the same floats),
            # without its bookkeeping (z deep-copied, the posterior copied, the residual,
            # S and K kept) that nothing here reads
            kf = self._kf
            h, r = kf.H, kf.R
            resid = np.array([x, y]) - np.dot(h, kf.x)
            pht = np.dot(kf.P, h.T)
            gain = np.dot(pht, np.linalg.inv(np.dot(h, pht) + r))
            kf.x = kf.x + np.dot(gain, resid)
            i_kh = self._eye - np.dot(gain, h)
            kf.P = np.dot(np.dot(i_kh, kf.P), i_kh.T) + np.dot(np.dot(gain, r), gain.T)
        self.last_measurement_time = stamp

    def state(self) -> tuple[float, float, float, float]:
        """(x, y, vx, vy), m and m/s; NaN before the first measurement."""
        if not self.initialised:
            return (math.nan,) * 4
        x, y, vx, vy = self._kf.x.tolist()
        return (x, y, vx, vy)

    def covariance(self) -> tuple[float, ...]:
        """P of (x, y, vx, vy), row-major (16 values); NaN before the first measurement."""
        if not self.initialised:
            return (math.nan,) * 16
        return tuple(self._kf.P.ravel().tolist())

    def age(self, now: float) -> float:
        """Age of the last measurement at time ``now``, s (inf if none)."""
        return now - self.last_measurement_time
