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


def _bag_like(n: int = 2000, truth_from: int = 0) -> dict[str, np.ndarray]:
    """Every column of a real-time bag whose recorder missed topics: NaN where a sample lacks."""
    from ethd_bag.schema import tick_columns
    t = np.arange(n) * 1e-3
    cols = {c: np.full(n, np.nan) for c in tick_columns()}
    cols['t'] = t
    cols['status'] = np.where(np.arange(n) % 10 == 0, 1.0, 0.0)  # every 10th tick stale
    for c in ('fe_x', 'fe_y', 'ft_x', 'ft_y', 'ring_x', 'ring_y'):
        cols[c] = np.zeros(n)
    cols['ring_y'] += 0.42
    cols['true_radius'][truth_from:] = 0.0075   # the truth and contact arrive late, or never
    return cols


def test_metrics_of_a_bag_with_empty_windows_warn_nothing_and_say_why():
    import warnings
    for cols in (_bag_like(), _bag_like(truth_from=2000)):
        with warnings.catch_warnings():
            warnings.simplefilter('error')  # a numpy RuntimeWarning fails the test
            m = compute_metrics(cols)
        assert m['stale_ticks'] == 200
        why = m['unavailable']
        for key, value in m.items():
            if isinstance(value, float) and math.isnan(value):
                assert isinstance(why.get(key), str) and why[key], key
        assert 'no sample of ethd/finger_truth at 2000 of 2000 ticks' in why['fe_steady_ripple_n']
        assert why['fe_on_s'].startswith('F_e never came on')


def test_summary_shows_scenario_time_and_stale_ticks():
    from ethd_analysis.report import sim_time, summary

    class Rec:
        scenario = {'name': 'fig12_smooth', 'duration': 4.5}
    assert sim_time(Rec(), 9.6) == 4.5
    Rec.scenario = {'name': 'x', 'duration': 4.5, 'loop': True}
    assert sim_time(Rec(), 9.6) == 9.6
    m = {'scenario': 'fig12_smooth', 'sim_time_s': 4.5, 'duration_s': 9.6, 'stale_ticks': 12,
         'unavailable': {'fe_on_s': 'F_e never came on'}}
    line = summary(m, 'realtime', 14.0)
    assert '4.50 s simulated' in line and '12 stale ticks' in line and '9.60 s' in line
    assert '1 metric(s) not available' in line
    m['ticks_by_status'] = {'OK': 17000, 'STALE': 1, 'INVALID': 0, 'TIMING': 2890}
    line = summary(m, 'realtime', 14.0)
    assert '19891 ticks, 17000 OK, 1 stale, 2890 timing' in line   # every refusal named
