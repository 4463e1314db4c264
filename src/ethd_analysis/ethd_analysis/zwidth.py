"""
The stability map (Z-width) of each law on this device: a K_e x B_e grid of virtual walls.

Each grid point plays the law's paper scenario (switch: fig09_switch, smooth: fig12_smooth)
headless with ``controller.k_e`` and ``controller.b_e`` set (both axes), and classifies the
contact from the run's columns (the bag's columns: the same schema) with
:func:`classify_contact`:

- ``stable``: one contact that settles: after the first touch, at most one contact loss before
  the hold, and in the hold the high-passed |F_e| stays below :data:`CHATTER_PP` peak to peak;
- ``bounces``: the wall throws the finger off repeatedly: :data:`BOUNCE_LOSSES` or more
  contact losses (|F_e| dropping below :data:`F_CONTACT` for at least :data:`LOSS_MIN` s)
  between the first touch and the end of the hold;
- ``chatter``: contact is kept but |F_e| oscillates at high frequency: in the hold, |F_e| minus
  its :data:`SMOOTH_WINDOW` s moving average spans more than :data:`CHATTER_PP` N peak to peak;
- ``guarded``: the controller's safe fallback took over (a tick with status != OK after the
  first touch: the timing guard's delay bound, zero torque, for walls whose modelled delay
  margin is below the loop's 1.5 ms even at ``timing_margin`` 4), or no contact at all.

The hold is the span of the operator's stationary push (the reference of ``ethd/finger_truth``
still, after the first touch). The passivity observer's verdict is summarised per point as the
share of contact ticks it called active, and its most negative episode energy.

Colgate & Schenkel (1997) give the passivity bound of a sampled virtual wall
K + B (z - 1) / (T z): b > K T / 2 + |B|, b the device's physical damping; the map draws
K = 2 (b - |B|) / T with b the Cartesian image of the joints' viscous friction at the
workspace centre (:func:`device_damping`), and with the operator's arm damping of the
scenarios (``finger.damping``) added to it.

Pure module: no rclpy.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

#: N, |F_e| above this: in contact
F_CONTACT = 0.05
#: s, a contact loss shorter than this is not counted (one noisy tick)
LOSS_MIN = 0.003
#: contact losses from the first touch to the end of the hold that make it "bounces"
BOUNCE_LOSSES = 3
#: s, moving-average window whose residual is the high-frequency part of |F_e|
SMOOTH_WINDOW = 0.02
#: N, high-frequency |F_e| peak to peak in the hold above this: "chatter"
CHATTER_PP = 0.6
#: m/s, the reference slower than this: the operator holds still
HOLD_SPEED = 1e-4
#: classes, in the map's legend order
CLASSES = ('stable', 'bounces', 'chatter', 'guarded')
#: the default grid
K_VALUES = (500.0, 1000.0, 2000.0, 4000.0, 8000.0)
B_VALUES = (2.0, 5.0, 10.0, 20.0)
LAWS = ('switch', 'smooth')
#: overrides of every map run: the timing guard at its widest (4x the modelled delay margin),
#: so that the map shows what the laws do rather than the guard's model-based refusal
MAP_SETS = ('controller.timing_margin=4.0',)


@dataclass(frozen=True)
class ZPoint:
    """One run of the map."""

    law: str
    k_e: float
    b_e: float
    sets: tuple[str, ...] = ()


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Start and end (exclusive) indices of the True runs of ``mask``."""
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def classify_contact(cols: dict[str, np.ndarray]) -> dict[str, Any]:
    """
    Classify one run's contact (see the module docstring for the criteria).

    :param cols: per-tick columns (``t``, ``fe_x``, ``fe_y``, ``status``, ``ref_x``,
        ``ref_y``; ``passivity`` and ``port_energy`` if recorded).
    :return: ``class`` and the numbers behind it: ``losses``, ``chatter_pp_n``,
        ``active_share``, ``energy_min_j``, ``first_touch_s``.
    """
    t = np.asarray(cols['t'], float)
    fe = np.hypot(cols['fe_x'], cols['fe_y'])
    contact = fe > F_CONTACT
    out: dict[str, Any] = {'losses': 0, 'chatter_pp_n': math.nan, 'active_share': math.nan,
                           'energy_min_j': math.nan, 'first_touch_s': math.nan}
    if not contact.any():
        out['class'] = 'guarded'
        return out
    k0 = int(np.argmax(contact))
    out['first_touch_s'] = float(t[k0])
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1e-3
    ref_speed = np.hypot(np.gradient(cols['ref_x'], t), np.gradient(cols['ref_y'], t))
    hold = (ref_speed < HOLD_SPEED) & (np.arange(len(t)) > k0)
    hold_runs = [r for r in _runs(hold) if r[1] - r[0] > 10]
    h0, h1 = (hold_runs[0] if hold_runs else (k0, len(t)))
    gaps = [(a, b) for a, b in _runs(~contact[k0:h1]) if (b - a) * dt >= LOSS_MIN]
    out['losses'] = len([g for g in gaps if g[1] + k0 < h1])
    n = max(1, int(round(SMOOTH_WINDOW / dt)))
    seg = fe[h0:h1]
    if len(seg) > n:
        smooth = np.convolve(seg, np.ones(n) / n, mode='same')
        hf = (seg - smooth)[n:-n] if len(seg) > 2 * n + 1 else seg - smooth
        out['chatter_pp_n'] = float(np.ptp(hf)) if len(hf) else 0.0
    if 'passivity' in cols:
        pv = np.asarray(cols['passivity'])[contact]
        out['active_share'] = float(np.mean(pv == 2)) if len(pv) else math.nan
        out['energy_min_j'] = float(np.nanmin(cols['port_energy']))
    status = np.asarray(cols['status'])[k0:]
    if np.any(status != 0):
        out['class'] = 'guarded'
    elif out['losses'] >= BOUNCE_LOSSES:
        out['class'] = 'bounces'
    elif out['chatter_pp_n'] > CHATTER_PP:
        out['class'] = 'chatter'
    else:
        out['class'] = 'stable'
    return out


def device_damping() -> float:
    """
    The device's physical damping in Cartesian terms, N.s/m.

    The smaller principal value of J^-T diag(viscous) J^-1 at the workspace centre (the
    joints' viscous friction, :class:`ethd_device.device.DeviceParams`).
    """
    from ethd_device.device import WORKSPACE_CENTRE, DeviceParams
    from ethd_device.five_bar import fk_jacobian, ik
    dev = DeviceParams()
    q = ik(dev.geometry, *WORKSPACE_CENTRE)
    j = np.array(fk_jacobian(dev.geometry, *q)[1]).reshape(2, 2)
    jinv = np.linalg.inv(j)
    b = jinv.T @ np.diag([dev.viscous, dev.viscous]) @ jinv
    return float(np.linalg.eigvalsh(b)[0])


def colgate_k_max(b: float, b_e: float, dt: float) -> float:
    """
    Colgate's bound b > K T / 2 + |B| solved for K: the stiffest passive wall, N/m (<= 0: none).

    :param b: N.s/m, the physical damping.
    :param b_e: N.s/m, the wall's virtual damping B.
    :param dt: s, the sample period T.
    """
    return 2.0 * (b - abs(b_e)) / dt


def grid(laws: tuple[str, ...] = LAWS, k_values: tuple[float, ...] = K_VALUES,
         b_values: tuple[float, ...] = B_VALUES, sets: tuple[str, ...] = ()) -> list[ZPoint]:
    """The runs of the map: law x K_e x B_e."""
    return [ZPoint(law, k, b, sets) for law in laws for k in k_values for b in b_values]


def run_zpoint(point: ZPoint) -> dict[str, Any]:
    """Run one grid point headless and classify it (top-level: picklable for the pool)."""
    from ethd_analysis.sweep import LAW_SCENARIOS
    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    over = [f'controller.mode={point.law}', f'controller.k_e=[{point.k_e}, {point.k_e}]',
            f'controller.b_e=[{point.b_e}, {point.b_e}]', *point.sets]
    scn = load_scenario(LAW_SCENARIOS[point.law], over)
    res = classify_contact(run(scn).ticks)
    res.update(law=point.law, k_e=point.k_e, b_e=point.b_e, operator_damping=scn.finger.damping,
               dt=scn.controller.dt)
    return res


def run_map(points: list[ZPoint], workers: int | None = None,
            progress: Callable[[int], None] | None = None,
            scheduler: str | None = None) -> list[dict[str, Any]]:
    """
    Every point in a process pool (:func:`ethd_analysis.pool.run_pool`); grid order.

    :param scheduler: ``tcp://HOST:PORT``: on that Dask cluster instead
        (:func:`ethd_analysis.dask_grid.map_on_cluster`; ``workers`` not used).
    """
    if scheduler is not None:
        from ethd_analysis.dask_grid import map_on_cluster
        return map_on_cluster(run_zpoint, points, scheduler, progress)
    from ethd_analysis.pool import run_pool
    return run_pool(run_zpoint, points, workers, progress)


def map_table(results: list[dict[str, Any]]) -> str:
    """Markdown: per law, a K_e x B_e table of the classes (and the numbers behind them)."""
    lines = ['# Stability map (Z-width): contact class per virtual wall K_e x B_e', '',
             f'b (device, Cartesian) = {device_damping():.3f} N.s/m; criteria in '
             '`ethd_analysis/zwidth.py`.', '']
    for law in dict.fromkeys(r['law'] for r in results):
        rs = [r for r in results if r['law'] == law]
        bs = sorted({r['b_e'] for r in rs})
        ks = sorted({r['k_e'] for r in rs})
        lines += [f'## {law}', '', '| K_e (N/m) \\ B_e (N.s/m) | ' +
                  ' | '.join(f'{b:g}' for b in bs) + ' |', '|---|' + '---|' * len(bs)]
        for k in ks:
            cells = []
            for b in bs:
                r = next(x for x in rs if x['k_e'] == k and x['b_e'] == b)
                cells.append(f"{r['class']} ({r['losses']} losses, "
                             f"{r['chatter_pp_n']:.2f} N p-p, active {r['active_share']:.0%})")
            lines.append(f'| {k:g} | ' + ' | '.join(cells) + ' |')
        lines.append('')
    return '\n'.join(lines)


_COLOURS = {'stable': 'tab:green', 'bounces': 'tab:orange', 'chatter': 'tab:red',
            'guarded': 'tab:gray'}
_MARKERS = {'stable': 'o', 'bounces': 's', 'chatter': 'X', 'guarded': 'v'}


def map_figure(results: list[dict[str, Any]], path: Path) -> Path:
    """One panel per law: the classes on the B_e x K_e plane, with Colgate's bound."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    laws = list(dict.fromkeys(r['law'] for r in results))
    fig, axes = plt.subplots(1, len(laws), figsize=(5.6 * len(laws), 5.0), squeeze=False)
    b_dev = device_damping()
    for ax, law in zip(axes[0], laws):
        rs = [r for r in results if r['law'] == law]
        for c in CLASSES:
            pts = [(r['b_e'], r['k_e']) for r in rs if r['class'] == c]
            if pts:
                ax.scatter(*zip(*pts), c=_COLOURS[c], marker=_MARKERS[c], s=90, label=c,
                           edgecolors='k', linewidths=0.5, zorder=3)
        bs = np.linspace(0.0, max(r['b_e'] for r in rs) * 1.05 + 1e-9, 200)
        dt, b_op = rs[0]['dt'], rs[0]['operator_damping']
        k_top = max(r['k_e'] for r in rs) * 1.6
        dev_lbl = (f'Colgate, b = {b_dev:.3f} N.s/m (device): K < '
                   f'{colgate_k_max(b_dev, 0.0, dt):.0f} N/m at B = 0, none for B > b')
        for b, style, lbl in ((b_dev, '--', dev_lbl),
                              (b_dev + b_op, ':', f'Colgate, b = {b_dev + b_op:.2f} N.s/m '
                               '(device + operator)')):
            k = np.array([colgate_k_max(b, x, dt) for x in bs])
            ok = k > 0
            ax.plot(bs[ok], np.minimum(k[ok], k_top), 'k' + style, lw=1.2, label=lbl)
        ax.set_yscale('log')
        ax.set_ylim(min(r['k_e'] for r in rs) / 1.6, k_top)
        ax.set_xlabel('B_e (N.s/m)')
        ax.set_ylabel('K_e (N/m)')
        ax.set_title(f'{law} law: contact on the virtual wall', fontsize=10)
        ax.grid(alpha=0.3, which='both')
        ax.legend(fontsize=7, loc='upper center', bbox_to_anchor=(0.5, -0.16), ncol=2)
    fig.suptitle('Z-width of each law (headless, fig09/fig12 scenarios); Colgate: '
                 'b > K T/2 + |B| passive below the line', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return Path(path)


def write_map(results: list[dict[str, Any]], out: Path) -> tuple[Path, Path, Path]:
    """Write ``out/zwidth.md``, ``out/zwidth.png`` and ``out/zwidth.json``."""
    out.mkdir(parents=True, exist_ok=True)
    md = out / 'zwidth.md'
    md.write_text(map_table(results))
    js = out / 'zwidth.json'
    js.write_text(json.dumps(results, indent=1, default=float))
    return md, map_figure(results, out / 'zwidth.png'), js
