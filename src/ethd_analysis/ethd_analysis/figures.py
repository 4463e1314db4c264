"""Figures in the paper's layout (Figs 9-12): position panel above, force panel below."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ethd_device.device import RING_RADIUS  # noqa: E402


def law_radius(cols: dict[str, np.ndarray]) -> float:
    """Finger radius the law used, recovered from the data: d_f,centre - d_f/e."""
    r = cols['c_d_fc'] - cols['d_f']
    r = r[np.isfinite(r)]
    return float(np.median(r)) if len(r) else float('nan')


def _panels(ax_pos, ax_force, cols: dict[str, np.ndarray], title: str,
            smooth: bool) -> None:
    t = cols['t']
    rf = law_radius(cols)
    fx = 1e3 * cols['ctl_f_x']
    ax_pos.plot(t, fx, color='tab:blue', lw=1.2, label="finger's avatar centre")
    if not smooth:
        ax_pos.plot(t, fx + 1e3 * rf, color='tab:blue', ls='--', lw=1,
                    label=f"finger's avatar periphery (R_f={1e3 * rf:.1f} mm)")
    rx = 1e3 * cols['ring_x']
    ax_pos.plot(t, rx, color='tab:red', lw=1.2, label='ring centre')
    ax_pos.plot(t, rx + 1e3 * RING_RADIUS, color='tab:red', ls='--', lw=1,
                label='ring periphery')
    tx = 1e3 * cols['true_x']
    ax_pos.plot(t, tx + 1e3 * cols['true_radius'], color='0.45', ls=':', lw=1,
                label='true finger periphery (sim)')
    wall = cols['c_px'][np.isfinite(cols['c_px'])]
    if len(wall):
        ax_pos.axhline(1e3 * float(np.median(wall)), color='tab:green', lw=1.5,
                       label='virtual wall')
    ax_pos.set_ylabel('Position X (mm)')
    ax_pos.set_title(title, fontsize=10)
    ax_pos.legend(fontsize=6, loc='lower right')
    ax_pos.grid(alpha=0.3)
    ax_force.plot(t, cols['ft_x'], color='tab:purple', lw=1, label='F_t')
    ax_force.plot(t, cols['fe_x'], color='tab:orange', lw=1.2, label='F_e')
    ax_force.set_ylabel('Forces (N)')
    ax_force.set_xlabel('Time (s)')
    ax_force.legend(fontsize=7, loc='lower right')
    ax_force.grid(alpha=0.3)


def figure(cols: dict[str, np.ndarray], title: str, path: str | Path,
           smooth: bool = False) -> Path:
    """Write one run's figure as PNG."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    _panels(a, b, cols, title, smooth)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def comparison_figure(runs: list[tuple[str, dict[str, np.ndarray], bool]],
                      path: str | Path) -> Path:
    """Several runs side by side, one column each."""
    n = max(len(runs), 1)
    fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 6), sharex=True, squeeze=False)
    for i, (title, cols, smooth) in enumerate(runs):
        _panels(axes[0, i], axes[1, i], cols, title, smooth)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)


def rerun_figure(cols: dict[str, np.ndarray], again: dict[str, np.ndarray], title: str,
                 path: Path) -> Path:
    """Recorded vs re-run: |F_e| and |F_t| above, joint torques below."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    t = cols['t']
    a.plot(t, np.hypot(cols['fe_x'], cols['fe_y']), color='tab:red', lw=1.2,
           label='|F_e| recorded')
    a.plot(t, np.hypot(again['fe_x'], again['fe_y']), color='tab:red', ls='--', lw=1,
           label='|F_e| re-run')
    a.plot(t, np.hypot(cols['ft_x'], cols['ft_y']), color='tab:green', lw=1.2,
           label='|F_t| recorded')
    a.plot(t, np.hypot(again['ft_x'], again['ft_y']), color='tab:green', ls='--', lw=1,
           label='|F_t| re-run')
    a.set_ylabel('force (N)')
    a.legend(fontsize=7, ncol=2)
    a.set_title(title, fontsize=9)
    for c, col in (('tau1', 'tab:blue'), ('tau2', 'tab:orange')):
        b.plot(t, cols[c], color=col, lw=1.2, label=f'{c} recorded')
        b.plot(t, again[c], color=col, ls='--', lw=1, label=f'{c} re-run')
    b.set_ylabel('torque (N.m)')
    b.set_xlabel('time (s)')
    b.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
