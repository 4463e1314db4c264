"""
Shared fixtures: the four paper experiments headless, once per pytest process; an Xvfb screen.

``make test`` runs each graph test file in a pytest process of its own, so it plays the four
runs once beforehand into the directory named by :data:`CACHE_ENV` (``ethd experiment
--headless --all --out DIR``); the fixture then reads their bags back instead of running them
again in every process. The first process to read them leaves what it read (the recordings and
their metrics) in :data:`PICKLE` there, and the later ones load that: reading and analysing the
four bags took 14 s in each of the four processes. Without the variable (a file run alone) it
runs them itself.
"""

import os
from pathlib import Path
import pickle
import select
import shutil
import subprocess

import pytest

#: environment variable naming a directory of the four headless runs (``ethd experiment
#: --headless --all`` layout)
CACHE_ENV = 'ETHD_TEST_PAPER_RUNS'
#: the file in that directory holding {name: (metrics, recording)} as read from its bags
PICKLE = 'paper_runs.pickle'


@pytest.fixture(scope='session')
def paper_runs(tmp_path_factory):
    """The four scenarios headless: (directory, {name: (metrics, recording)})."""
    from ethd_analysis.report import recording_metrics
    from ethd_bag.bag_read import read_recording
    from ethd_bringup.experiment import run_headless
    from ethd_sim.scenario import PAPER_SCENARIOS
    cached = os.environ.get(CACHE_ENV)
    if cached and all((Path(cached) / n / 'metrics.json').is_file() for n in PAPER_SCENARIOS):
        out = Path(cached)
        if (out / PICKLE).is_file():
            with (out / PICKLE).open('rb') as f:
                return out, pickle.load(f)
        runs = {}
        for name in PAPER_SCENARIOS:
            rec = read_recording(out / name / 'bag')
            runs[name] = (recording_metrics(rec, name), rec)
        part = out / f'{PICKLE}.{os.getpid()}'
        with part.open('wb') as f:
            pickle.dump(runs, f, protocol=pickle.HIGHEST_PROTOCOL)
        part.replace(out / PICKLE)  # whole or not at all
        return out, runs
    out = Path(tmp_path_factory.mktemp('paper'))
    runs = {}
    for name in PAPER_SCENARIOS:
        metrics, rec, _ = run_headless(name, out, [])
        runs[name] = (metrics, rec)
    return out, runs


#: the X server of the window tests (``scripts/setup.sh`` installs it as root)
XVFB = shutil.which('Xvfb')


@pytest.fixture(scope='module')
def display():
    """A fresh Xvfb server on a free display (``-displayfd``): its DISPLAY value."""
    if XVFB is None:
        pytest.skip('Xvfb is not installed (scripts/setup.sh installs it with apt-get when '
                    'run as root or with sudo)')
    r, w = os.pipe()
    proc = subprocess.Popen([XVFB, '-displayfd', str(w), '-screen', '0', '1280x900x24',
                             '-nolisten', 'tcp'], pass_fds=(w,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    os.close(w)
    try:
        ready, _, _ = select.select([r], [], [], 20.0)
        number = os.read(r, 64).decode().strip() if ready else ''
        assert number.isdigit(), f'Xvfb did not start (exit code {proc.poll()})'
        yield f':{number}'
    finally:
        os.close(r)
        proc.terminate()
        proc.wait(timeout=10)
