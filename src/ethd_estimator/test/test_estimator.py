"""Finger centre estimators, calibration and the Kalman extrapolation."""

import math

import numpy as np
import pytest

from ethd_device.ring_sensors import COUNT_MAX, CountModel, RingSensors, fit_count_model
from ethd_estimator.centre import circle_fit, polygon_centre
from ethd_estimator.estimator import EstimatorConfig, FingerEstimator, Scan
from ethd_estimator.kalman import FingerKalman

SENSORS = RingSensors()


def test_circle_fit_recovers_known_circle_noiseless():
    ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    cx, cy, r = 0.002, -0.001, 0.0075
    pts = np.column_stack((cx + r * np.cos(ang), cy + r * np.sin(ang)))
    est = circle_fit(pts)
    assert (est.x, est.y, est.radius) == pytest.approx((cx, cy, r), abs=1e-12)


def test_polygon_centre_of_regular_polygon():
    ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    pts = np.column_stack((0.001 + 0.007 * np.cos(ang), 0.002 + 0.007 * np.sin(ang)))
    est = polygon_centre(pts)
    assert (est.x, est.y) == pytest.approx((0.001, 0.002), abs=1e-12)


@pytest.mark.parametrize('model', ['sensors', 'points'])
def test_circle_fit_from_sensor_readings_noiseless(model):
    est = FingerEstimator(EstimatorConfig(method='circle_fit', circle_model=model))
    counts = SENSORS.read((0.002, 0.001), 0.0075, None)
    c = est.centre(counts, SENSORS.angles)
    assert math.hypot(c.x - 0.002, c.y - 0.001) < 2e-5
    assert c.radius == pytest.approx(0.0075, abs=5e-5)


METHODS = [{'method': 'polygon'}, {'method': 'circle_fit', 'circle_model': 'points'},
           {'method': 'circle_fit', 'circle_model': 'sensors'}]


@pytest.mark.parametrize('method', METHODS)
@pytest.mark.parametrize('offset', [(0.0, 0.0), (0.003, 0.0), (0.0, -0.004), (0.003, 0.003)])
def test_centre_error_within_paper_precision_under_noise(method, offset):
    est = FingerEstimator(EstimatorConfig(**method))
    rng = np.random.default_rng(42)
    errs = [math.hypot(c.x - offset[0], c.y - offset[1]) for c in (
        est.centre(SENSORS.read(offset, 0.0075, rng), SENSORS.angles) for _ in range(300))]
    assert max(errs) < 3e-4  # the paper's +-0.3 mm


@pytest.mark.parametrize('model', ['sensors', 'points'])
def test_missing_and_saturated_sensors_are_handled(model):
    est = FingerEstimator(EstimatorConfig(method='circle_fit', circle_model=model))
    counts = SENSORS.read((0.0044, 0.0), 0.0075, None).astype(np.int64)
    assert counts[0] == COUNT_MAX     # finger 0.1 mm from sensor 0: saturated
    counts[[5, 9, 11]] = 0            # read errors: nothing returned
    c = est.centre(counts.astype(np.uint16), SENSORS.angles)
    assert c.used == 13
    assert math.hypot(c.x - 0.0044, c.y) < 5e-4


def test_too_few_sensors_rejects_scan():
    est = FingerEstimator()
    counts = np.zeros(16, np.uint16)
    assert not est.add_scan(counts, SENSORS.angles, (0.0, 0.42), 0.0)
    assert est.rejected_scans == 1
    assert not est.tick(0.001).valid


def test_calibration_fit_recovers_model():
    true = CountModel()
    d = np.linspace(0.001, 0.02, 40)
    c = np.array([true.counts(x) for x in d])
    fit = fit_count_model(d, c)
    assert fit.gain == pytest.approx(true.gain, rel=1e-3)
    assert fit.offset == pytest.approx(true.offset, rel=1e-2)
    assert fit.background == pytest.approx(true.background, abs=2.0)


def test_count_model_round_trip():
    m = CountModel()
    for d in (0.001, 0.0045, 0.009):
        assert m.distance(m.counts(d)) == pytest.approx(d, abs=1e-9)
    assert math.isnan(m.distance(m.background))


def test_kalman_extrapolates_constant_velocity():
    kf = FingerKalman(dt=1e-3)
    v = 0.3
    t = 0.0
    for k in range(600):
        t = k * 1e-3
        kf.predict()
        if k % 3 == 0:
            kf.update(v * t, 0.42, t)
    x, y, vx, _ = kf.state()
    assert x == pytest.approx(v * t, abs=1e-4)
    assert vx == pytest.approx(v, rel=0.05)
    assert kf.age(t) == pytest.approx(t - 597e-3)


@pytest.mark.parametrize('n', [1, 3, 4, 40])
def test_kalman_n_period_predict_is_n_one_period_predicts(n):
    """predict(n): F^n and the accumulated Q, the same filter as n predicts of one period."""
    one, many = FingerKalman(dt=1e-3), FingerKalman(dt=1e-3)
    for kf in (one, many):
        kf.update(0.01, -0.02, 0.0)
        kf.predict(3)
        kf.update(0.0102, -0.0201, 0.003)  # a moving finger: P no longer diagonal, v != 0
    before = many.state()
    for _ in range(n):
        one.predict()
    many.predict(n)
    assert np.allclose(many.state(), one.state(), rtol=1e-12, atol=1e-15)
    assert np.allclose(many.covariance(), one.covariance(), rtol=1e-10, atol=1e-18)
    assert abs(many.state()[0] - before[0]) > 1e-7  # it did move
    f, q = many.transition(n)
    assert f[0, 2] == pytest.approx(n * 1e-3) and np.allclose(q, q.T)


def test_estimator_reports_base_frame_and_age():
    est = FingerEstimator()
    counts = SENSORS.read((0.001, 0.0), 0.0075, None)
    out = est.tick(0.0, Scan(counts, SENSORS.angles, (0.01, 0.42), 0.0))
    assert out.valid
    assert out.x == pytest.approx(0.011, abs=2e-4)
    assert est.tick(0.002).age == pytest.approx(0.002)


@pytest.mark.parametrize('n', [8, 15, 17, 32])
def test_scan_of_another_sensor_count_rejected(n):
    est = FingerEstimator()
    ring = RingSensors(count=n)
    counts = ring.read((0.001, 0.0), 0.0075, None).astype(np.uint16)
    assert not est.add_scan(counts, ring.angles, (0.0, 0.42), 0.0)
    assert est.rejected_scans == 1
    good = SENSORS.read((0.001, 0.0), 0.0075, None).astype(np.uint16)
    assert est.add_scan(good, SENSORS.angles, (0.0, 0.42), 0.0)


def test_counts_and_angles_must_match():
    est = FingerEstimator()
    good = SENSORS.read((0.001, 0.0), 0.0075, None).astype(np.uint16)
    assert not est.add_scan(good, SENSORS.angles[:8], (0.0, 0.42), 0.0)


@pytest.mark.parametrize('rf,scale', [(0.005, 1.0), (0.0075, 1.0), (0.010, 1.0),
                                      (0.0075, 5.0), (0.010, 5.0)])
def test_sensor_model_fit_no_less_precise_clear_of_the_ring(rf, scale):
    # the finger anywhere at least 0.5 mm clear of the ring, the count noise scaled by
    # ``scale`` (5: the paper profile's); p95 of the centre error against the points fit's
    rng = np.random.default_rng(3)
    fits = {m: FingerEstimator(EstimatorConfig(circle_model=m)) for m in ('sensors', 'points')}
    errs: dict[str, list[float]] = {m: [] for m in fits}
    clear = SENSORS.ring_radius - rf - 5e-4
    for _ in range(300):
        rho, a = clear * math.sqrt(rng.uniform()), rng.uniform(0.0, 2 * math.pi)
        f = (rho * math.cos(a), rho * math.sin(a))
        counts = SENSORS.read(f, rf, rng, scale)
        for m, est in fits.items():
            c = est.centre(counts, SENSORS.angles)
            errs[m].append(math.hypot(c.x - f[0], c.y - f[1]))
    p95 = {m: np.percentile(e, 95) for m, e in errs.items()}
    assert p95['sensors'] <= p95['points'] * 1.02


def test_bad_circle_model_refused():
    with pytest.raises(ValueError, match='circle_model'):
        EstimatorConfig(circle_model='ellipse')


def test_min_sensors_must_fit_the_ring():
    with pytest.raises(ValueError, match='sensor_count'):
        EstimatorConfig(min_sensors=20)
    assert EstimatorConfig(sensor_count=32, min_sensors=20).min_sensors == 20
