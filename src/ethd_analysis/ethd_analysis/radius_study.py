"""
Figs 10-11 with the finger radius measured in use: fixed wrong R_f vs ``estimated`` vs smooth.

For every true finger radius (default 5, 7.5, 10 mm) the study plays headless:

- ``fig09``: fig09_switch with R_f = the true radius (the reference behaviour);
- ``fig10 fixed`` / ``fig11 fixed``: the scenarios as shipped (R_f = 11 mm / 3 mm, wrong);
- ``fig10 estimated`` / ``fig11 estimated``: the same with ``finger_radius_source=estimated``;
- ``smooth``: fig12_smooth (R_f,max = 11 mm) with that finger.

It tabulates the paper's claims (:data:`ethd_analysis.sweep.SWEEP_METRICS`) and the
convergence time of the R_f in use (:func:`convergence_time`). Pure module: no rclpy.
"""

from __future__ import annotations

from collections.abc import Callable
import math
from pathlib import Path
from typing import Any

import numpy as np

#: m, the R_f in use within this of the true radius: converged
CONVERGED_WITHIN = 2.5e-4
#: the true radii of the study, m
RADII = (0.005, 0.0075, 0.01)
#: run label -> (scenario, overrides)
RUNS: dict[str, tuple[str, tuple[str, ...]]] = {
    'fig09 (R_f = true)': ('fig09_switch', ('controller.finger_radius={r}',)),
    'fig10 fixed 11 mm': ('fig10_switch_over', ()),
    'fig10 estimated': ('fig10_switch_over', ('controller.finger_radius_source=estimated',)),
    'fig11 fixed 3 mm': ('fig11_switch_under', ()),
    'fig11 estimated': ('fig11_switch_under', ('controller.finger_radius_source=estimated',)),
    'smooth (fig12)': ('fig12_smooth', ()),
}


def convergence_time(cols: dict[str, np.ndarray], within: float = CONVERGED_WITHIN) -> float:
    """
    The first time from which the R_f in use stays within ``within`` of the true radius, s.

    :param cols: per-tick columns with ``t``, ``rf_used`` and ``true_radius``.
    :return: s from the start; NaN if it never gets (and stays) there.
    """
    t, rf, true = (np.asarray(cols[k], float) for k in ('t', 'rf_used', 'true_radius'))
    bad = np.flatnonzero(~(np.abs(rf - true) < within))
    if len(bad) == 0:
        return 0.0
    return math.nan if bad[-1] + 1 >= len(t) else float(t[bad[-1] + 1])


def run_one(label: str, radius: float) -> dict[str, Any]:
    """One run of the study (top-level: picklable)."""
    from ethd_analysis.metrics import compute_metrics
    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    name, over = RUNS[label]
    cols = run(load_scenario(name, [f'finger.radius={radius}',
                                    *(o.format(r=radius) for o in over)])).ticks
    m = compute_metrics(cols)
    m.update(run=label, radius=radius, converge_s=convergence_time(cols),
             rf_in_contact_mm=_rf_in_contact(cols))
    return m


def _rf_in_contact(cols: dict[str, np.ndarray]) -> tuple[float, float]:
    """(min, max) of the R_f in use while F_e is rendered, mm."""
    on = np.hypot(cols['fe_x'], cols['fe_y']) > 0
    rf = np.asarray(cols['rf_used'])[on]
    return (float(rf.min() * 1e3), float(rf.max() * 1e3)) if len(rf) else (math.nan, math.nan)


def run_study(radii: tuple[float, ...] = RADII, workers: int | None = None,
              progress: Callable[[int], None] | None = None,
              scheduler: str | None = None) -> list[dict[str, Any]]:
    """
    Every run x radius in a process pool, in (radius, run) order.

    :param scheduler: ``tcp://HOST:PORT``: on that Dask cluster instead (``workers`` not used).
    """
    jobs = [(lbl, r) for r in radii for lbl in RUNS]
    if scheduler is not None:
        from ethd_analysis.dask_grid import map_on_cluster
        return map_on_cluster(_run_job, jobs, scheduler, progress)
    from ethd_analysis.pool import run_pool
    return run_pool(_run_job, jobs, workers, progress)


def _run_job(job: tuple[str, float]) -> dict[str, Any]:
    """:func:`run_one` of a (label, radius) pair (top-level: picklable for the pool)."""
    return run_one(*job)


def study_table(results: list[dict[str, Any]]) -> str:
    """Markdown: one row per run, the claims, the convergence time, R_f in contact."""
    from ethd_analysis.sweep import SWEEP_METRICS, _fmt
    head = ['true radius (mm)', 'run', *(lbl for _, lbl, _ in SWEEP_METRICS),
            'R_f converged (s)', 'R_f in contact (mm)']
    lines = ['# Figs 10-11 with finger_radius_source estimated', '',
             f'R_f converged: the R_f in use stays within {CONVERGED_WITHIN * 1e3:g} mm of the '
             'true radius from then on (- : never).', '',
             '| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    for r in results:
        lo, hi = r['rf_in_contact_mm']
        lines.append(f"| {r['radius'] * 1e3:g} | {r['run']} | "
                     + ' | '.join(_fmt(f, r.get(k)) for k, _, f in SWEEP_METRICS)
                     + f" | {_fmt('{:.3f}', r['converge_s'])} | "
                     + (f'{lo:.2f}-{hi:.2f}' if math.isfinite(lo) else '-') + ' |')
    return '\n'.join(lines) + '\n'


def study_figure(results: list[dict[str, Any]], path: Path) -> Path:
    """Contact cycles, first-touch gap, parasitic force per run, one group per radius."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    keys = (('touch_cycles_before_steady', 'contact cycles'),
            ('wall_gap_at_first_touch_mm', 'first-touch gap (mm)'),
            ('parasitic_force_n', 'parasitic force (N)'),
            ('overshoot_contact_n', 'overshoot at contact (N)'))
    radii = sorted({r['radius'] for r in results})
    labels = list(RUNS)
    fig, axes = plt.subplots(1, len(keys), figsize=(4.2 * len(keys), 3.6))
    w = 0.8 / len(labels)
    for ax, (key, title) in zip(axes, keys):
        for i, lbl in enumerate(labels):
            ys = [next((x.get(key) for x in results if x['radius'] == r and x['run'] == lbl),
                       None) for r in radii]
            ys = [math.nan if y is None else float(y) for y in ys]
            ax.bar(np.arange(len(radii)) + (i - len(labels) / 2 + 0.5) * w, ys, w, label=lbl)
        ax.set_xticks(range(len(radii)), [f'{r * 1e3:g} mm' for r in radii])
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, axis='y')
    axes[0].legend(fontsize=6)
    fig.suptitle('switch law with R_f fixed (wrong) vs estimated, smooth law; true finger '
                 'radius on x', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return Path(path)


def write_study(results: list[dict[str, Any]], out: Path) -> tuple[Path, Path]:
    """Write ``out/radius_study.md`` and ``out/radius_study.png``."""
    out.mkdir(parents=True, exist_ok=True)
    md = out / 'radius_study.md'
    md.write_text(study_table(results))
    return md, study_figure(results, out / 'radius_study.png')
