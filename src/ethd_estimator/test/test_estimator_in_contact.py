"""
The estimators with the finger pressed against the ring's inner surface (issue 11, part 4).

The finger (a disc of radius 5, 7.5 or 10 mm) sits against the ring in seven directions,
touching (pad not compressed) or pressed 1 or 2 mm into its pad (2 mm: the ~8 N of the paper's
steady contact through the sim's 4000 N/m pad); 20 noisy scans each. Sensors near the contact
saturate (a covered sensor reads the saturated count plus noise: about half its readings fall
just below 65535) and the contour is cut by the ring. The contour-point methods (the paper's
polygon, the circle through the points) take those readings as points about 0.5 mm inside the
ring and are pulled towards the ring centre; the default circle fit through the sensors' model
reads them as one-sided constraints and is not. Run as a script it prints the table of errors.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethd_device.ring_sensors import RingSensors
from ethd_estimator.estimator import EstimatorConfig, FingerEstimator

SENSORS = RingSensors()
DIRECTIONS = np.radians([0.0, 11.25, 22.5, 45.0, 90.0, 180.0, 200.0])
PAPER_PRECISION = 3e-4  # m
#: table name -> estimator settings
METHODS = {'polygon': {'method': 'polygon'},
           'circle_fit points': {'method': 'circle_fit', 'circle_model': 'points'},
           'circle_fit sensors': {'method': 'circle_fit', 'circle_model': 'sensors'},
           'circle_fit sensors, radius learned': {'method': 'circle_fit'}}
#: scans at the ring centre before the contact scans, per method (the finger's radius learned)
LEARN_SCANS = {'circle_fit sensors, radius learned': 60}


def contact_scans(config: EstimatorConfig, finger_radius: float, press: float,
                  scans: int = 20, learn: int = 0, seed: int = 1) -> np.ndarray:
    """
    Centre errors of an estimator with the finger against the ring, scan by scan.

    :param press: m, how far the finger's disc goes past the ring's inner surface.
    :param learn: scans at the ring centre first (the finger's radius learned).
    :return: array (directions, scans, 2) of (error, radial error) in m; radial < 0: towards
        the ring centre.
    """
    est = FingerEstimator(config)
    rng = np.random.default_rng(seed)
    for _ in range(learn):
        est.centre(SENSORS.read((0.0, 0.0), finger_radius, rng), SENSORS.angles)
    out = np.empty((len(DIRECTIONS), scans, 2))
    c = SENSORS.ring_radius - finger_radius + press
    for k, a in enumerate(DIRECTIONS):
        f = (c * math.cos(a), c * math.sin(a))
        for j in range(scans):
            e = est.centre(SENSORS.read(f, finger_radius, rng), SENSORS.angles)
            out[k, j] = (math.hypot(e.x - f[0], e.y - f[1]),
                         (e.x - f[0]) * math.cos(a) + (e.y - f[1]) * math.sin(a))
    return out


def contact_errors(method: str, finger_radius: float, press: float,
                   scans: int = 20, seed: int = 1) -> tuple[float, float]:
    """
    (largest error, mean radial error) in m of ``method`` (a key of :data:`METHODS`).

    See :func:`contact_scans`.
    """
    errs = contact_scans(EstimatorConfig(**METHODS[method]), finger_radius, press, scans,
                         LEARN_SCANS.get(method, 0), seed)
    return float(errs[..., 0].max()), float(errs[..., 1].mean())


def test_the_default_is_the_sensor_model_fit():
    c = EstimatorConfig()
    assert (c.method, c.circle_model) == ('circle_fit', 'sensors')


@pytest.mark.parametrize('learned', [False, True])
@pytest.mark.parametrize('press', [0.0, 0.001, 0.002])
@pytest.mark.parametrize('radius', [0.0075, 0.010])
def test_sensor_model_fit_holds_the_paper_precision_against_the_ring(radius, press, learned):
    method = 'circle_fit sensors, radius learned' if learned else 'circle_fit sensors'
    worst, bias = contact_errors(method, radius, press)
    assert worst < 0.5 * PAPER_PRECISION      # measured: 0.06 to 0.13 mm
    assert abs(bias) < 2e-5                   # measured: under 0.01 mm


def test_sensor_model_fit_tail_against_the_ring():
    # 2000 scans per case: no covered sensor read as a point (the band is 5 sigma wide)
    for radius in (0.0075, 0.010):
        worst, _ = contact_errors('circle_fit sensors', radius, 0.002, scans=300, seed=7)
        assert worst < 0.7 * PAPER_PRECISION  # measured: 0.16 / 0.15 mm


@pytest.mark.parametrize('radius', [0.0075, 0.010])
def test_touching_contour_methods_are_pulled_towards_the_ring_centre(radius):
    _, bias_polygon = contact_errors('polygon', radius, 0.0)
    _, bias_points = contact_errors('circle_fit points', radius, 0.0)
    assert bias_polygon < bias_points < -5e-5


@pytest.mark.xfail(strict=True, reason='the contour-point methods: pressed 2 mm, the covered '
                   'sensors read as points inside the ring pull them ~1 mm towards its centre')
@pytest.mark.parametrize('method', ['polygon', 'circle_fit points'])
@pytest.mark.parametrize('radius', [0.0075, 0.010])
def test_pressed_finger_contour_methods_within_the_paper_precision(method, radius):
    worst, _ = contact_errors(method, radius, 0.002)
    assert worst < PAPER_PRECISION


@pytest.mark.parametrize('method', ['circle_fit sensors', 'circle_fit sensors, radius learned'])
def test_small_finger_pressed_2mm_is_outside_the_paper_precision(method):
    # known limit: a 5 mm finger pressed 2 mm is seen only by the sensors at the contact
    # (saturated: one-sided), a few off-axis rays and the far sensors 15-17 mm away (sigma_d
    # ~0.25 mm); the sensors between see nothing. The fit's optimum is then up to 0.5 mm from
    # the true centre with E no higher than there (the scan does not tell them apart): scan
    # noise of 0.2-0.3 mm s.d. along the ring, not a bias (next test). Measured 0.83 / 0.79 mm,
    # fresh / radius learned; the contour methods are further off
    worst, _ = contact_errors(method, 0.005, 0.002)
    assert PAPER_PRECISION < worst < 0.9e-3
    for contour in ('polygon', 'circle_fit points'):
        assert contact_errors(contour, 0.005, 0.002)[0] > worst


def direction_biases(finger_radius: float, press: float,
                     config: EstimatorConfig | None = None) -> np.ndarray:
    """Mean radial error (m) per direction of the default fit with the radius learned."""
    learn = LEARN_SCANS['circle_fit sensors, radius learned']
    errs = contact_scans(config or EstimatorConfig(), finger_radius, press, learn=learn)
    return errs[..., 1].mean(axis=1)


@pytest.mark.parametrize('press', [0.0, 0.001, 0.002])
@pytest.mark.parametrize('radius', [0.005, 0.0075, 0.010])
def test_pressed_finger_centre_is_not_biased_in_any_direction(radius, press):
    # the second start outwards (DiscFitSettings.contact_probe): without it a 5 mm finger
    # pressed 2 mm between two sensors (11.25 deg) was fitted 0.66 mm inwards, every scan
    biases = direction_biases(radius, press)
    assert np.abs(biases).max() < 1e-4    # measured: at most 0.06 mm


def test_without_the_outward_start_the_small_pressed_finger_is_biased():
    from ethd_estimator.disc_fit import DiscFitSettings
    config = EstimatorConfig(disc=DiscFitSettings(contact_probe=0.0))
    between = list(DIRECTIONS).index(math.radians(11.25))  # between two sensors
    assert direction_biases(0.005, 0.002, config)[between] < -5e-4   # measured: -0.66 mm


@pytest.mark.parametrize('press', [0.0, 0.001])
def test_small_finger_touching_or_pressed_1mm_with_its_radius_learned_within_the_precision(
        press):
    # measured 0.08 / 0.14 mm (fresh: 0.33 / 0.88 mm)
    assert contact_errors('circle_fit sensors, radius learned', 0.005, press)[0] \
        < PAPER_PRECISION


if __name__ == '__main__':
    print('| R_f (mm) | press (mm) | method | max error (mm) | mean radial error (mm) |')
    print('|---|---|---|---|---|')
    for r in (0.005, 0.0075, 0.010):
        for press in (0.0, 0.001, 0.002):
            for m in METHODS:
                w, b = contact_errors(m, r, press)
                print(f'| {1e3 * r:g} | {1e3 * press:g} | {m} | {1e3 * w:.3f} | {1e3 * b:+.3f} |')
