"""
Both estimators with the finger pressed against the ring's inner surface (issue 11, part 4).

The finger (a disc of radius 5, 7.5 or 10 mm) sits against the ring in seven directions,
touching (pad not compressed) or pressed 2 mm into its pad (the ~8 N of the paper's steady
contact through the sim's 4000 N/m pad); 20 noisy scans each. Sensors near the contact
saturate or read 0 and the contour is cut by the ring, so both estimators are pulled towards
the ring centre. Run as a script it prints the table of errors.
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


def contact_errors(method: str, finger_radius: float, press: float,
                   scans: int = 20, seed: int = 1) -> tuple[float, float]:
    """
    Centre errors of ``method`` with the finger against the ring.

    :param press: m, how far the finger's disc goes past the ring's inner surface.
    :return: (largest error, mean radial error) in m; radial < 0: towards the ring centre.
    """
    est = FingerEstimator(EstimatorConfig(method=method))
    rng = np.random.default_rng(seed)
    errs, radial = [], []
    c = SENSORS.ring_radius - finger_radius + press
    for a in DIRECTIONS:
        f = (c * math.cos(a), c * math.sin(a))
        for _ in range(scans):
            e = est.centre(SENSORS.read(f, finger_radius, rng), SENSORS.angles)
            errs.append(math.hypot(e.x - f[0], e.y - f[1]))
            radial.append((e.x - f[0]) * math.cos(a) + (e.y - f[1]) * math.sin(a))
    return max(errs), float(np.mean(radial))


@pytest.mark.parametrize('radius', [0.0075, 0.010])
def test_touching_circle_fit_holds_the_paper_precision(radius):
    worst, _ = contact_errors('circle_fit', radius, 0.0)
    assert worst < PAPER_PRECISION


@pytest.mark.parametrize('radius', [0.0075, 0.010])
def test_touching_polygon_is_more_biased_than_the_circle_fit(radius):
    _, bias_polygon = contact_errors('polygon', radius, 0.0)
    _, bias_circle = contact_errors('circle_fit', radius, 0.0)
    assert bias_polygon < bias_circle < 0.0


@pytest.mark.parametrize('method', ['polygon', 'circle_fit'])
def test_small_finger_against_the_ring_is_outside_the_paper_precision(method):
    # known limit: a 5 mm finger against the ring leaves the far sensors > 14 mm away
    worst, _ = contact_errors(method, 0.005, 0.0)
    assert worst > PAPER_PRECISION


@pytest.mark.xfail(strict=True, reason='issue 11 part 4, open: pressed 2 mm, both estimators '
                   'are biased about 1 mm towards the ring centre')
@pytest.mark.parametrize('method', ['polygon', 'circle_fit'])
@pytest.mark.parametrize('radius', [0.0075, 0.010])
def test_pressed_finger_within_the_paper_precision(method, radius):
    worst, _ = contact_errors(method, radius, 0.002)
    assert worst < PAPER_PRECISION


if __name__ == '__main__':
    print('| R_f (mm) | press (mm) | method | max error (mm) | mean radial error (mm) |')
    print('|---|---|---|---|---|')
    for r in (0.005, 0.0075, 0.010):
        for press in (0.0, 0.001, 0.002):
            for m in ('polygon', 'circle_fit'):
                w, b = contact_errors(m, r, press)
                print(f'| {1e3 * r:g} | {1e3 * press:g} | {m} | {1e3 * w:.3f} | {1e3 * b:+.3f} |')
