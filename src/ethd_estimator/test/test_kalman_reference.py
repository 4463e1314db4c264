"""FingerKalman's own predict and update give filterpy's KalmanFilter's floats, bit for bit."""

from __future__ import annotations

import math

from filterpy.kalman import KalmanFilter
import numpy as np

from ethd_estimator.kalman import FingerKalman


def _reference(fk: FingerKalman) -> KalmanFilter:
    """The filterpy filter with the same model, state and covariance as ``fk``."""
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.F, kf.H, kf.Q, kf.R = (fk._kf.F.copy(), fk._kf.H.copy(), fk._kf.Q.copy(),
                              fk._kf.R.copy())
    kf.x, kf.P = fk._kf.x.copy(), fk._kf.P.copy()
    return kf


def test_predict_and_update_match_filterpy_bit_for_bit():
    rng = np.random.default_rng(7)
    fk = FingerKalman(1e-3, 10.0, 1.5e-4)
    fk.update(0.01, 0.2, 0.0)
    ref = _reference(fk)
    for _ in range(400):
        n = int(rng.integers(1, 6))
        fk.predict(n)
        f, q = fk.transition(n)
        ref.predict(F=f, Q=q)
        x, y = (float(v) for v in rng.normal([0.01, 0.2], 0.003))
        fk.update(x, y, 0.0)
        ref.update(np.array([x, y]))
        assert fk._kf.x.tobytes() == ref.x.tobytes()
        assert fk._kf.P.tobytes() == ref.P.tobytes()
    assert fk.state() == tuple(float(v) for v in ref.x)
    assert fk.covariance() == tuple(float(v) for v in ref.P.ravel())
    assert all(type(v) is float for v in fk.state() + fk.covariance())


def test_before_the_first_measurement_state_is_nan():
    fk = FingerKalman()
    fk.predict(3)
    assert all(math.isnan(v) for v in fk.state() + fk.covariance())
