"""
Metrics of one recorded run, computed from the recorded columns only (bag or headless log).

Definitions (forces on the x/y plane, magnitudes; "touch" = ring-on-finger force from the
sim's ground truth above 0.05 N; "F_e on" = |F_e| above 0.05 N):

- ``fe_on_s`` / ``fe_off_s``: first / last time F_e is on.
- ``touch_cycles_before_steady``: touch onsets before the longest touch (the steady contact):
  1 means a single clean contact; more means bumps.
- ``release_cycles_after_steady``: touch onsets after the steady contact ended.
- ``wall_gap_at_first_touch_mm``: signed distance of the true finger periphery to the nearest
  object at the first touch (n . (closest point - true centre) - true radius).
- ``wall_gap_at_fe_on_mm``, ``touching_at_fe_on``: the same gap when F_e first appears, and
  whether the finger then touched the ring.
- ``layer_depth_mm``: gap at first touch minus gap at F_e on: how much deeper F_e engages than
  the first felt contact (two layers when several mm).
- ``parasitic_force_n``: peak ring-on-finger force before F_e is on (force felt while the
  virtual object is not yet displayed).
- ``overshoot_contact_n`` / ``overshoot_release_n``: peak of |F_t + F_e| above its 100 ms
  running median, within [-0.1, +0.2] s of F_e on / off: force spikes the law adds to a
  smooth force profile.
- ``ft_peak_transition_n``: peak |F_t| within 0.2 s of F_e on / off.
- ``fe_rise_max_rate_n_per_s``: peak rate of |F_e| over 5 ms during the 0.3 s after F_e on.
- ``tracking_error_rms_mm`` / ``tracking_error_max_mm``: |X_r - X_f,true| while the true
  finger periphery is more than R_r from the nearest object (free space).
- ``ft_free_peak_n``: peak |F_t| in that free space. ``min_clearance_free_mm``: smallest gap
  between finger and ring inner surface there (< 0 means they touched).
- ``fe_peak_n``: peak |F_e|.
- ``fe_steady_ripple_n``: peak-to-peak |F_e| over the steady-contact window: the ticks of the
  steady contact (the longest touch) at which the operator's target has been at rest for at
  least 0.1 s (it moves less than 1 um per tick); NaN without such a window. A quantisation
  limit cycle shows here.
- ``fe_over_steady_n``: peak |F_e| minus the median |F_e| of the steady-contact window: a peak
  of F_e above its steady value (about 0: none); NaN without such a window.
- ``stale_ticks``: ticks the controller gave zero torque for stale or missing inputs;
  ``ticks_by_status``: the ticks of each status (OK, STALE, INVALID, TIMING).
- ``unavailable``: metric -> why it is NaN (no such window in the run, or the ticks of the
  window lack a topic's sample: a real-time bag whose recorder missed messages). Only the
  samples present are used: no reduction over an empty window, so no numpy warnings.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ethd_bag.schema import STATUS_NAMES
from ethd_device.device import RING_RADIUS

TOUCH_N = 0.05
FE_ON_N = 0.05
STEADY_SETTLE_S = 0.1   # s the target must have been at rest for the steady-contact window
REST_STEP_M = 1e-6      # m per tick: the target is at rest below this


def _edges(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) index pairs of the True runs of a mask (end exclusive)."""
    m = np.concatenate(([False], mask, [False])).astype(int)
    d = np.diff(m)
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def _running_median(x: np.ndarray, width: int) -> np.ndarray:
    half = width // 2
    pad = np.pad(x, half, mode='edge')
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * half + 1)
    return np.median(win, axis=1)


def _peak(x: np.ndarray) -> float:
    """Largest finite value of ``x``; NaN when it has none (never a numpy warning)."""
    x = x[np.isfinite(x)]
    return float(x.max()) if len(x) else math.nan


def _window(t: np.ndarray, t0: float, before: float, after: float) -> np.ndarray:
    return (t >= t0 - before) & (t <= t0 + after)


def steady_window(cols: dict[str, np.ndarray]) -> np.ndarray:
    """
    Mask of the steady-contact window (see ``fe_steady_ripple_n``).

    :param cols: a run's columns (``t``, ``fc_x``/``fc_y``, ``ref_x``/``ref_y``).
    :return: a boolean mask over the ticks (all False when there is no steady contact).
    """
    t = cols['t']
    mask = np.zeros(len(t), dtype=bool)
    runs = _edges(np.hypot(cols['fc_x'], cols['fc_y']) > TOUCH_N)
    if not runs or len(t) < 2:
        return mask
    start, end = max(runs, key=lambda r: r[1] - r[0])
    step = np.hypot(np.diff(cols['ref_x']), np.diff(cols['ref_y']))
    rest = np.concatenate(([False], step < REST_STEP_M))
    dt = float(np.median(np.diff(t)))
    settle = max(1, int(round(STEADY_SETTLE_S / dt)))
    for a, b in _edges(rest):
        lo, hi = max(a + settle, start), min(b, end)
        if lo < hi:
            mask[lo:hi] = True
    return mask


def fe_steady_ripple(cols: dict[str, np.ndarray]) -> float:
    """
    Peak-to-peak |F_e| (N) over the steady-contact window; NaN without one.

    :param cols: a run's columns.
    """
    w = steady_window(cols)
    if not w.any():
        return math.nan
    fe = np.hypot(np.nan_to_num(cols['fe_x'][w]), np.nan_to_num(cols['fe_y'][w]))
    return float(fe.max() - fe.min())


def compute_metrics(cols: dict[str, np.ndarray]) -> dict[str, Any]:
    """Metrics of one run from its columns (see the module docstring)."""
    t = cols['t']
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1e-3
    fe = np.hypot(np.nan_to_num(cols['fe_x']), np.nan_to_num(cols['fe_y']))
    ft = np.hypot(np.nan_to_num(cols['ft_x']), np.nan_to_num(cols['ft_y']))
    fsum = np.hypot(np.nan_to_num(cols['fe_x'] + cols['ft_x']),
                    np.nan_to_num(cols['fe_y'] + cols['ft_y']))
    fc = np.hypot(cols['fc_x'], cols['fc_y'])
    radius = cols['true_radius']  # /ethd/finger_truth is a required topic
    # true periphery gap to the nearest object, from the estimated-finger contact geometry
    gap = (cols['c_nx'] * (cols['c_px'] - cols['true_x'])
           + cols['c_ny'] * (cols['c_py'] - cols['true_y']) - radius)
    touch = fc > TOUCH_N
    fe_on = fe > FE_ON_N
    out: dict[str, Any] = {'duration_s': float(t[-1] - t[0]) if len(t) else 0.0}
    runs = _edges(touch)
    on_idx = np.flatnonzero(fe_on)
    nan = math.nan
    if len(on_idx):
        i_on, i_off = int(on_idx[0]), int(on_idx[-1])
        out['fe_on_s'] = float(t[i_on])
        out['fe_off_s'] = float(t[i_off])
        out['wall_gap_at_fe_on_mm'] = float(1e3 * gap[i_on])
        out['touching_at_fe_on'] = bool(touch[i_on])
        out['parasitic_force_n'] = _peak(fc[:i_on]) if i_on > 0 else 0.0
        med = _running_median(fsum, max(3, int(round(0.1 / dt))))
        spike = fsum - med
        w_on = _window(t, t[i_on], 0.1, 0.2)
        w_off = _window(t, t[i_off], 0.2, 0.1)
        out['overshoot_contact_n'] = _peak(spike[w_on])
        out['overshoot_release_n'] = _peak(spike[w_off])
        w_tr = _window(t, t[i_on], 0.2, 0.2) | _window(t, t[i_off], 0.2, 0.2)
        out['ft_peak_transition_n'] = _peak(ft[w_tr])
        lag = max(1, int(round(0.005 / dt)))
        rise = _window(t, t[i_on], 0.0, 0.3)
        rate = np.abs(fe[lag:] - fe[:-lag]) / (lag * dt)
        out['fe_rise_max_rate_n_per_s'] = _peak(rate[rise[lag:]])
    else:
        for k in ('fe_on_s', 'fe_off_s', 'wall_gap_at_fe_on_mm', 'parasitic_force_n',
                  'overshoot_contact_n', 'overshoot_release_n', 'ft_peak_transition_n',
                  'fe_rise_max_rate_n_per_s'):
            out[k] = nan
        out['touching_at_fe_on'] = False
    if runs:
        longest = max(range(len(runs)), key=lambda i: runs[i][1] - runs[i][0])
        out['touch_cycles_before_steady'] = longest + 1
        out['release_cycles_after_steady'] = len(runs) - longest - 1
        out['wall_gap_at_first_touch_mm'] = float(1e3 * gap[runs[0][0]])
        out['steady_touch_s'] = float((runs[longest][1] - runs[longest][0]) * dt)
    else:
        out['touch_cycles_before_steady'] = 0
        out['release_cycles_after_steady'] = 0
        out['wall_gap_at_first_touch_mm'] = nan
        out['steady_touch_s'] = 0.0
    out['layer_depth_mm'] = out['wall_gap_at_first_touch_mm'] - out['wall_gap_at_fe_on_mm']
    free = np.nan_to_num(gap, nan=np.inf) > RING_RADIUS
    err = np.hypot(cols['ring_x'] - cols['true_x'], cols['ring_y'] - cols['true_y'])
    free &= np.isfinite(gap)  # a tick without its contact or truth sample is not known free
    free_err = free & np.isfinite(err)
    if free_err.any():
        e = err[free_err]
        out['tracking_error_rms_mm'] = float(1e3 * np.sqrt(np.mean(e ** 2)))
        out['tracking_error_max_mm'] = float(1e3 * np.max(e))
        out['min_clearance_free_mm'] = float(
            1e3 * np.min(RING_RADIUS - radius[free_err] - e))
    else:
        for k in ('tracking_error_rms_mm', 'tracking_error_max_mm', 'min_clearance_free_mm'):
            out[k] = nan
    out['ft_free_peak_n'] = float(ft[free].max()) if free.any() else nan
    out['fe_peak_n'] = float(fe.max()) if len(fe) else nan
    out['finger_force_peak_n'] = float(fc.max()) if len(fc) else nan
    out['fe_steady_ripple_n'] = fe_steady_ripple(cols)
    w = steady_window(cols)
    out['fe_over_steady_n'] = float(fe.max() - np.median(fe[w])) if w.any() else nan
    out['stale_ticks'] = int(np.sum(cols['status'] == 1))
    out['ticks_by_status'] = {name: int(np.sum(cols['status'] == code))
                              for code, name in STATUS_NAMES.items()}
    out['unavailable'] = _unavailable(out, cols, bool(len(on_idx)), bool(runs),
                                      bool(np.isfinite(gap).any()), bool(free.any()))
    return out


def _unavailable(out: dict[str, Any], cols: dict[str, np.ndarray], fe_on: bool, touch: bool,
                 gap_known: bool, free: bool) -> dict[str, str]:
    """Why each NaN metric of ``out`` is NaN."""
    n = len(cols['t'])
    missing = {name: int(np.sum(~np.isfinite(cols[c]))) for name, c in (
        ('ethd/finger_truth', 'true_x'), ('ethd/contact', 'c_nx'),
        ('ethd/controller_state', 'fe_x'))}
    lacking = ', '.join(f'{t} at {k} of {n} ticks' for t, k in missing.items() if k)
    gaps = f' (no sample of {lacking})' if lacking else ''
    reasons = {}
    for key, v in out.items():
        if not (isinstance(v, float) and math.isnan(v)):
            continue
        if key in ('tracking_error_rms_mm', 'tracking_error_max_mm', 'min_clearance_free_mm',
                   'ft_free_peak_n'):
            why = ('no tick in free space (finger more than R_r from every object)' if gap_known
                   else 'the finger-object gap is unknown at every tick') if not free else \
                'no free-space tick with the ring and the true finger'
        elif key == 'fe_steady_ripple_n':
            why = 'no steady contact with the target at rest for 0.1 s'
        elif key in ('wall_gap_at_first_touch_mm', 'layer_depth_mm') and not touch:
            why = 'the finger never touched the ring'
        elif not fe_on:
            why = 'F_e never came on'
        else:
            why = 'not computable from the samples present'
        reasons[key] = why + gaps
    return reasons


#: What the paper reports for each experiment, beside our metrics in the table.
PAPER_CLAIMS = {
    'fig09_switch': 'works; overshoots ~3 N at contact and release; F_t up to 1.5 N in free space',
    'fig10_switch_over': 'F_e before the finger touches the ring; ring backs into the finger, '
                         'repeated bumps',
    'fig11_switch_under': 'finger hits ring before avatar contact: parasitic tracking force, then '
                          'F_e ~R_f,true - R_f deeper (two layers)',
    'fig12_smooth': 'no peak of F_t nor F_e; F_e rises smoothly; ring waits at the wall',
}
