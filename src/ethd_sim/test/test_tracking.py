"""Free-space tracking at the paper's limits: 0.45 m/s and 10 m/s^2, finger never touched."""

import numpy as np

from ethd_sim.headless import run
from ethd_sim.scenario import load_scenario


def _back_and_forth(amplitude=0.0332, seg=0.1385, n=6, x0=-0.017):
    pts = [[0.0, x0, 0.42], [0.2, x0, 0.42]]
    t = 0.2
    for i in range(n):
        t += seg
        pts.append([round(t, 4), x0 + (amplitude if i % 2 == 0 else 0.0), 0.42])
        t += 0.05
        pts.append([round(t, 4), pts[-1][1], 0.42])
    return pts


def test_tracks_finger_at_paper_speed_without_touching():
    traj = _back_and_forth()
    scn = load_scenario('fig12_smooth', [
        f'trajectory={traj}', 'duration=1.4',
        'scene={objects: [{id: far, type: half_plane, point: [0.5, 0], normal: [-1, 0]}]}',
        # stiff operator so that the finger follows the target's speed and acceleration
        'finger.stiffness=20000', 'finger.damping=250', 'finger.mass=0.05'])
    log = run(scn)
    T = log.ticks
    speed = np.hypot(T['true_vx'], T['true_vy'])
    acc = np.abs(np.gradient(T['true_vx'], T['t']))
    assert speed.max() >= 0.43          # the finger really moves at ~0.45 m/s
    assert acc.max() >= 9.5             # ... with ~10 m/s^2
    touch = np.hypot(T['fc_x'], T['fc_y'])
    assert touch.max() == 0.0           # never touched the ring
    err = np.hypot(T['ring_x'] - T['true_x'], T['ring_y'] - T['true_y'])
    assert err.max() < 0.0045           # R_r - R_f
