"""The paper-comparison report: metrics and figure of a run, runs compared, the metrics table."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from ethd_analysis.contact2d import contact2d_metrics
from ethd_analysis.figures import comparison_figure, figure
from ethd_analysis.figures2d import figure2d, is_2d
from ethd_analysis.metrics import PAPER_CLAIMS, compute_metrics
from ethd_bag.bag_read import Recording


def _json_safe(d: dict[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in d.items()}


def sim_time(rec: Recording, span: float) -> float:
    """
    Simulated time of a recording, s.

    It is the scenario's duration (the sim plays exactly that, one step per period, also when a
    real-time loop loses periods); without a scenario, or for a looped or interactive one (they
    run until stopped), the span of the recorded ticks.

    :param span: s, the recorded ticks' span (wall clock in a real-time bag).
    """
    scn = rec.scenario or {}
    duration = scn.get('duration')
    if (isinstance(duration, (int, float)) and not isinstance(duration, bool)
            and math.isfinite(duration) and not scn.get('loop')
            and scn.get('name') != 'interactive'):
        return float(duration)
    return span


def summary(metrics: dict[str, Any], timing: str, wall: float) -> str:
    """
    The one-line summary of a run: simulated time, the ticks by status, metrics not available.

    Every status that is not OK is named with its count (stale, invalid, timing: each a tick of
    zero torque), so that a run the controller refused in part cannot read as a clean one.
    """
    by = metrics.get('ticks_by_status')
    if by:
        ticks = f"{sum(by.values())} ticks, {by.get('OK', 0)} OK" + ''.join(
            f', {n} {name.lower()}' for name, n in by.items() if name != 'OK' and n)
    else:
        ticks = f"{metrics['stale_ticks']} stale ticks"
    text = (f"{metrics['scenario']}: {timing}, {metrics['sim_time_s']:.2f} s simulated "
            f"(ticks span {metrics['duration_s']:.2f} s), {ticks}, in {wall:.1f} s")
    missing = metrics.get('unavailable') or {}
    if missing:
        text += f"; {len(missing)} metric(s) not available (see metrics.json 'unavailable')"
    return text


def recording_metrics(rec: Recording, name: str) -> dict[str, Any]:
    """The metrics of one recording (those :func:`analyse_recording` writes), nothing written."""
    metrics = compute_metrics(rec.columns)
    metrics['sim_time_s'] = sim_time(rec, metrics['duration_s'])
    metrics.update(contact2d_metrics(rec.columns))
    metrics['scenario'] = name
    metrics['mode'] = rec.modes[-1] if rec.modes else ''
    return metrics


def analyse_recording(rec: Recording, out_dir: Path, name: str) -> dict[str, Any]:
    """
    Metrics and figure of one recording into ``out_dir``.

    The metrics include the contact-in-2-D ones (:mod:`ethd_analysis.contact2d`); a 2-D run
    (:func:`ethd_analysis.figures2d.is_2d`) also gets ``figure_2d.png``.
    """
    metrics = recording_metrics(rec, name)
    smooth = metrics['mode'] == 'smooth'
    (out_dir / 'metrics.json').write_text(json.dumps(_json_safe(metrics), indent=2) + '\n')
    figure(rec.columns, name, out_dir / 'figure.png', smooth=smooth)
    if is_2d(rec.columns, rec.scenario):
        figure2d(rec.columns, rec.scenario, name, out_dir / 'figure_2d.png')
    return metrics


#: Position pairs compared between a graph run and the headless run (m).
COMPARED = (('ring_x', 'ring_y'), ('true_x', 'true_y'), ('ctl_f_x', 'ctl_f_y'))
MATCH_TOLERANCE = 5e-5  # m: issue 4's 0.05 mm


def compare_runs(rec: Recording, ref: dict[str, np.ndarray]) -> dict[str, Any]:
    """
    Largest step-by-step differences between two runs' columns (graph bag vs headless log).

    :return: steps of each, max distance (m) per compared position, max |torque| difference.
    """
    t, rt = rec.columns['t'], ref['t']
    n = min(len(t), len(rt))
    out: dict[str, Any] = {'steps': len(t), 'steps_ref': len(rt)}
    for cx, cy in COMPARED:
        d = np.hypot(rec.columns[cx][:n] - ref[cx][:n], rec.columns[cy][:n] - ref[cy][:n])
        out[f'max_{cx[:-2]}_m'] = float(np.nanmax(d)) if n else math.nan
    out['max_tau_nm'] = float(max(np.nanmax(np.abs(rec.columns[c][:n] - ref[c][:n]))
                                  for c in ('tau1', 'tau2'))) if n else math.nan
    worst = max(out[f'max_{cx[:-2]}_m'] for cx, _ in COMPARED)
    out['match'] = bool(len(t) == len(rt) and worst < MATCH_TOLERANCE)
    return out


def graph_vs_headless(rec: Recording, name: str, overrides: list[str]) -> str:
    """One line: how far a graph run is from the headless run of the same scenario."""
    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    log = run(load_scenario(name, overrides))
    c = compare_runs(rec, log.ticks)
    return (f"{log.scenario.name}: {c['steps']} graph steps, {c['steps_ref']} headless; max "
            f"difference ring {c['max_ring_m'] * 1e3:.6f} mm, true finger "
            f"{c['max_true_m'] * 1e3:.6f} mm, estimated finger {c['max_ctl_f_m'] * 1e3:.6f} mm, "
            f"torque {c['max_tau_nm']:.3g} N.m: "
            f"{'MATCH (< 0.05 mm)' if c['match'] else 'DIFFERENT'}")


TABLE_ROWS = (
    ('touch_cycles_before_steady', 'touch cycles before steady contact', '{:.0f}'),
    ('release_cycles_after_steady', 'touch cycles after release', '{:.0f}'),
    ('wall_gap_at_first_touch_mm', 'finger-wall gap at first touch (mm)', '{:+.2f}'),
    ('wall_gap_at_fe_on_mm', 'finger-wall gap when F_e appears (mm)', '{:+.2f}'),
    ('touching_at_fe_on', 'finger touches ring when F_e appears', '{}'),
    ('layer_depth_mm', 'F_e engages deeper than first touch by (mm)', '{:+.2f}'),
    ('parasitic_force_n', 'force on finger before F_e (N)', '{:.2f}'),
    ('overshoot_contact_n', 'force overshoot at contact (N)', '{:.2f}'),
    ('overshoot_release_n', 'force overshoot at release (N)', '{:.2f}'),
    ('ft_peak_transition_n', 'peak F_t at transitions (N)', '{:.2f}'),
    ('fe_rise_max_rate_n_per_s', 'peak F_e rise rate (N/s)', '{:.0f}'),
    ('ft_free_peak_n', 'peak F_t in free space (N)', '{:.2f}'),
    ('tracking_error_rms_mm', 'free-space tracking error RMS (mm)', '{:.2f}'),
    ('min_clearance_free_mm', 'min finger-ring clearance in free space (mm)', '{:.2f}'),
    ('fe_peak_n', 'peak F_e (N)', '{:.2f}'),
    ('fe_steady_ripple_n', 'F_e ripple in steady contact, peak to peak (N)', '{:.3f}'),
)


def _fmt(fmt: str, v: Any) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return '-'
    return fmt.format(v)


def metrics_table(results: list[dict[str, Any]]) -> str:
    """Markdown table of metrics, one column per run, with the paper's findings below."""
    names = [r['scenario'] for r in results]
    lines = ['| metric | ' + ' | '.join(names) + ' |',
             '|---|' + '---|' * len(names)]
    for key, label, fmt in TABLE_ROWS:
        lines.append(f'| {label} | ' + ' | '.join(_fmt(fmt, r.get(key)) for r in results) + ' |')
    lines.append('')
    lines.append('What the paper reports:')
    for n in names:
        if n in PAPER_CLAIMS:
            lines.append(f'- {n}: {PAPER_CLAIMS[n]}')
    return '\n'.join(lines)


def comparison(results: list[tuple[str, Recording]], path: Path) -> Path:
    """One figure with every run side by side."""
    return comparison_figure(
        [(n, r.columns, bool(r.modes) and r.modes[-1] == 'smooth') for n, r in results], path)
