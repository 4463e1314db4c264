"""
``ethd view`` for real: a window on an Xvfb screen, live on a lockstep graph, then on its bag.

A lockstep ``fig12_smooth`` graph runs (recorded by the recorder) while ``ethd_view view`` runs
as a process of its own with DISPLAY on a fresh Xvfb server and takes two screenshots, at
0.55 s and 0.8 s of sim time (the approach; ``--screenshot``: the canvas the Tk window
shows, with a JSON note of the axes' pixel boxes, the ring's pixel and the time shown).
The pictures are checked by colour: the ring's green pixels in the top view moved between the
shots and sit where the data says; the F_t, F_e and gain traces have pixels in their plots.
Then the recorded bag is replayed (``ethd view BAG``) and its shots checked against the bag's
own columns. Skipped only when Xvfb is not installed (``scripts/setup.sh`` installs it with
apt-get as root).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import shutil
import subprocess
import time

import numpy as np
import pytest

from ethd_bag.bag_read import read_recording
from ethd_bringup.graph_run import prepare, start_graph
from ethd_bringup.process import start, stop_all
from ethd_tools.cli import main
from ethd_view.figure import COLORS

XVFB = shutil.which('Xvfb')
#: screenshots at these times of the approach (s): the ring moves right ~10 mm in between
SHOTS = ['--screenshot-at', '0.55', '--screenshot-at', '0.8']
needs_xvfb = pytest.mark.skipif(XVFB is None, reason='Xvfb is not installed (scripts/setup.sh '
                                'installs it with apt-get when run as root or with sudo)')


def _view(args: list[str], display: str, logs: Path, timeout: float = 90.0) -> str:
    """Run ``ethd_view view ARGS`` with DISPLAY; return its output (it must exit 0)."""
    view = start('ethd_view', 'view', args, logs, dict(os.environ, DISPLAY=display))
    try:
        code = view.proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        view.proc.kill()
        raise AssertionError(f'ethd view did not finish: {view.tail()}') from None
    assert code == 0, view.tail()
    return view.log.read_text()


def _shot(path: Path) -> tuple[np.ndarray, dict]:
    import matplotlib.image as mimage
    img = (mimage.imread(path)[:, :, :3] * 255).round().astype(int)
    return img, json.loads(Path(f'{path}.json').read_text())


def _mask(img: np.ndarray, colour: str, box: list[float], tol: int = 40) -> np.ndarray:
    """Pixels of ``colour`` inside ``box`` (left, top, right, bottom), full-image coordinates."""
    rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
    m = np.all(np.abs(img - rgb) < tol, axis=2)
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    out = np.zeros_like(m)
    out[y0:y1, x0:x1] = m[y0:y1, x0:x1]
    return out


def _ring_centre(img: np.ndarray, info: dict) -> tuple[float, float]:
    """Centroid of the ring's green pixels in the top view."""
    ys, xs = np.nonzero(_mask(img, COLORS['ring'], info['regions']['scene']))
    assert len(xs) > 100, 'no ring drawn in the top view'
    return float(xs.mean()), float(ys.mean())


def _check_picture(img: np.ndarray, info: dict) -> tuple[float, float]:
    """A shot shows the ring where the data says and the three traces; the ring's centroid."""
    assert info['window']['mapped'] and info['window']['width'] > 600
    cx, cy = _ring_centre(img, info)
    px, py = info['ring_pixel']
    assert abs(cx - px) < 4 and abs(cy - py) < 4, ((cx, cy), (px, py))
    reg = info['regions']
    for key, colour in (('ft', COLORS['ft']), ('fe', COLORS['fe']), ('gain', COLORS['gain'])):
        # a trace of 1.2 px over >= 0.2 s of the 10 s window: >= 10 px (more: longer runs)
        assert _mask(img, colour, reg[key]).sum() > 10, f"no {key} trace at t = {info['t']}"
    assert info['status'] == 'OK' and info['mode'] == 'smooth'
    return cx, cy


@pytest.fixture(scope='module')
def live_run(display, tmp_path_factory):
    """A recorded lockstep graph, viewed live: (the two shots, the bag)."""
    tmp = tmp_path_factory.mktemp('view')
    quick = {n: {'lockstep_timeout': 0.5} for n in ('ethd_estimator', 'ethd_virtual_env',
                                                      'ethd_controller')}
    _, d = prepare('fig12_smooth', tmp, 'lockstep', ['duration=120'], quick, record=True)
    procs = start_graph(d, 'lockstep', record=True)
    try:
        out = _view(['--screenshot', str(tmp / 'live.png'), *SHOTS], display, tmp)
    finally:
        codes = stop_all(procs)   # SIGINT: the recorder closes the bag
    assert all(c == 0 for c in codes.values()), codes
    return out, [tmp / 'live-0.png', tmp / 'live-1.png'], d / 'bag', tmp


@needs_xvfb
def test_live_view_of_a_lockstep_graph(live_run):
    out, shots, _, _ = live_run
    assert out.count('screenshot') == 2, out
    (a, ia), (b, ib) = (_shot(p) for p in shots)
    ca, cb = _check_picture(a, ia), _check_picture(b, ib)
    assert ia['t'] >= 0.55 and ib['t'] >= 0.8
    # the approach (x: -28.5 mm to -18.5 mm): the ring's pixels moved right (+x)
    assert cb[0] - ca[0] > 10, (ca, cb, ia['t'], ib['t'])


@needs_xvfb
def test_bag_replay_shows_the_recorded_data(live_run, display):
    _, _, bag, tmp = live_run
    rec = read_recording(bag)
    t = rec.columns['t']
    assert t[-1] >= 0.8, f'only {t[-1]:.2f} s recorded'
    t0 = time.monotonic()
    # a quarter of real time: a slow machine's frame (0.4 s of wall time has been seen) then
    # moves the replay by 0.1 s, so the two shots do not both land on the bag's end
    out = _view([str(bag), '--start', '0.4', '--rate', '0.25', '--screenshot',
                 str(tmp / 'bag.png'), *SHOTS],
                display, tmp / 'bagview')
    wall = time.monotonic() - t0
    assert out.count('screenshot') == 2, out
    (a, ia), (b, ib) = _shot(tmp / 'bag-0.png'), _shot(tmp / 'bag-1.png')
    for img, info in ((a, ia), (b, ib)):
        _check_picture(img, info)
        k = int(np.searchsorted(t, info['t'] + 1e-9)) - 1   # the tick it shows: the bag's
        assert info['ring'] == pytest.approx([rec.columns['ring_x'][k],
                                              rec.columns['ring_y'][k]], abs=1e-12)
    assert 0.55 <= ia['t'] < ib['t'] and ib['t'] >= 0.8   # it plays (from 0.4 s)
    assert wall < 30.0
    assert _ring_centre(b, ib)[0] - _ring_centre(a, ia)[0] > 10


def test_view_errors_are_one_line(tmp_path, capsys, monkeypatch):
    bad = tmp_path / 'bad'
    bad.mkdir()
    (bad / 'metadata.yaml').write_text('not: a bag\n')
    assert main(['view', str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith('ethd view: error:') and len(err.strip().splitlines()) == 1
    monkeypatch.delenv('DISPLAY', raising=False)
    assert main(['view']) == 2
    err = capsys.readouterr().err
    assert 'DISPLAY is not set' in err and len(err.strip().splitlines()) == 1
