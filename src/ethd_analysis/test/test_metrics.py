"""The metrics of issue 11: the steady-contact window and the F_e ripple in it."""

from __future__ import annotations

import math

import numpy as np

from ethd_analysis.metrics import compute_metrics, fe_steady_ripple, steady_window
from ethd_analysis.report import TABLE_ROWS, metrics_table


def _cols(ripple: float = 0.1, touch: bool = True) -> dict[str, np.ndarray]:
    """A 3 s run: target moves for 1 s, rests 1 s (in contact), moves again."""
    t = np.arange(3000) * 1e-3
    ref = np.clip(t, 0.0, 1.0) * 0.03 - np.clip(t - 2.0, 0.0, 1.0) * 0.03
    inside = (t > 0.5) & (t < 2.5)
    fc = np.where(inside & touch, 5.0, 0.0)
    fe = np.where(inside, 5.0 + 2.0 * (t - 0.5) * (t < 1.0)
                  + 0.5 * ripple * np.sign(np.sin(2 * np.pi * 355 * t)), 0.0)
    z = np.zeros_like(t)
    return {'t': t, 'ref_x': ref, 'ref_y': z + 0.42, 'fc_x': -fc, 'fc_y': z,
            'fe_x': -fe, 'fe_y': z}


def test_steady_window_is_the_rest_of_the_target_in_contact_after_settling():
    w = steady_window(_cols())
    t = np.arange(3000) * 1e-3
    assert w.any()
    assert t[w].min() >= 1.1 - 1e-9 and t[w].max() < 2.0 + 1e-9


def test_ripple_is_peak_to_peak_in_the_window_only():
    assert math.isclose(fe_steady_ripple(_cols(0.1)), 0.1, abs_tol=1e-9)
    assert math.isclose(fe_steady_ripple(_cols(0.0)), 0.0, abs_tol=1e-12)  # the ramp is outside


def test_no_contact_no_window():
    assert math.isnan(fe_steady_ripple(_cols(touch=False)))


def test_ripple_in_metrics_and_table():
    cols = _cols(0.2)
    n = len(cols['t'])
    for k in ('ft_x', 'ft_y', 'c_nx', 'c_ny', 'c_px', 'c_py', 'true_x', 'true_y', 'ring_x',
              'ring_y', 'status'):
        cols[k] = np.zeros(n)
    cols['true_radius'] = np.full(n, 0.0075)
    m = compute_metrics(cols)
    assert math.isclose(m['fe_steady_ripple_n'], 0.2, abs_tol=1e-9)
    assert 'fe_steady_ripple_n' in {k for k, _, _ in TABLE_ROWS}
    m['scenario'] = 'x'
    assert 'F_e ripple in steady contact' in metrics_table([m])
