"""
``ethd sweep`` as a user meets it: real processes, signals to the process group.

Ctrl-C (SIGINT to the group, as a terminal sends it) and SIGTERM (to the group as ``timeout``
sends it, or to the parent alone as ``kill PID``) stop the parent and its workers within a
few seconds, keep the finished runs in ``sweep.md`` and exit 130 / 143. Large grids need
``--yes``, every sweep prints its estimate first, bad ``--workers``, empty grids and a
user's own ``sweep.md`` are refused with one line and exit 2.
"""

from __future__ import annotations

import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import time

from proc_helpers import group_alive, unwritable
import pytest

ROOT = Path(__file__).resolve().parents[3]
N = 600
#: 600 short runs (1 s simulated each) of one law, stopped after the first few
GRID = 'finger.radius=' + ','.join(f'{0.005 + i * 1e-5:.5f}' for i in range(N))


def _sweep(*args: str) -> subprocess.CompletedProcess:
    """``ethd sweep ARGS`` in a session of its own; the whole group is killed at 60 s."""
    cmd = [sys.executable, '-m', 'ethd_tools.cli', 'sweep', *args]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=ROOT, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=60)
    finally:
        if group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def _one_error_line(proc: subprocess.CompletedProcess) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert 'Traceback' not in proc.stderr + proc.stdout
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith('ethd sweep: error: '), lines
    return lines[0]


@pytest.mark.parametrize('sig, to_group, code', [
    (signal.SIGINT, True, 130),    # Ctrl-C in a terminal
    (signal.SIGTERM, True, 143),   # timeout 60 ethd sweep ...
    (signal.SIGTERM, False, 143),  # kill PID
])
def test_a_signal_stops_parent_and_workers_and_keeps_the_finished_runs(tmp_path, sig,
                                                                       to_group, code):
    out = tmp_path / 'out'
    err = tmp_path / 'stderr'
    with open(err, 'w') as ferr, open(tmp_path / 'stdout', 'w') as fout:
        proc = subprocess.Popen(
            [sys.executable, '-m', 'ethd_tools.cli', 'sweep', GRID, '--law', 'switch',
             '--set', 'duration=1', '--workers', '2', '--out', str(out)],
            stdout=fout, stderr=ferr, cwd=ROOT, start_new_session=True)
    pgid = proc.pid
    try:
        end = time.monotonic() + 90.0
        done = 0
        while time.monotonic() < end and done < 2 and proc.poll() is None:
            found = re.findall(rf'(\d+)/{N}', err.read_text())
            done = int(found[-1]) if found else 0
            time.sleep(0.1)
        assert done >= 2, err.read_text()
        assert proc.poll() is None, 'the sweep ended before the signal'
        if to_group:
            os.killpg(pgid, sig)
        else:
            os.kill(proc.pid, sig)
        t0 = time.monotonic()
        rc = proc.wait(timeout=5.0)
        while group_alive(pgid) and time.monotonic() - t0 < 5.0:
            time.sleep(0.05)
        assert not group_alive(pgid), 'pool workers left running'
    finally:
        if group_alive(pgid):
            os.killpg(pgid, signal.SIGKILL)
        proc.wait()
    text = err.read_text()
    assert rc == code, text
    assert 'Traceback' not in text, text
    md = (out / 'sweep.md').read_text()
    m = re.search(rf'Interrupted: (\d+) of {N} runs finished', md)
    assert m, md
    rows = [ln for ln in md.splitlines() if ln.startswith('| switch |')]
    assert len(rows) == int(m.group(1)) >= 2, md
    said = [ln for ln in text.splitlines() if ln.startswith('ethd sweep: ')]
    assert said == [f'ethd sweep: interrupted, {m.group(1)} of {N} runs finished: wrote '
                    f'{out / "sweep.md"} and {out / "sweep.png"}; the same command with '
                    f'--resume runs only the rest ({out / "sweep_results.jsonl"} has the runs '
                    'done)'], text
    kept = (out / 'sweep_results.jsonl').read_text().splitlines()
    assert len(kept) >= int(m.group(1)), 'a finished run missing from the results file'
    stdout = (tmp_path / 'stdout').read_text()
    assert stdout.startswith(f'sweep {GRID.split("=")[0]}: {N} runs on 2 workers: about '), \
        stdout


def test_a_grid_over_1000_runs_needs_yes(tmp_path):
    grid = 'finger.radius=' + ','.join(f'{0.005 + i * 1e-6:.6f}' for i in range(1001))
    proc = _sweep(grid, '--law', 'switch', '--out', str(tmp_path / 'out'))
    line = _one_error_line(proc)
    assert '1001 runs' in line and '--yes' in line, line
    assert proc.stdout.startswith('sweep finger.radius: 1001 runs on '), proc.stdout
    assert 'about ' in proc.stdout.splitlines()[0]
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('args, says', [
    (('--workers', '0'), '--workers 0'),
    (('--workers', '-3'), '--workers -3'),
    (('finger.radius=',), 'empty value'),
    (('--named', 'EMPTY'), 'no values'),
    (('--law', ','), 'no law'),
])
def test_bad_workers_and_empty_grids_refused_with_one_line(tmp_path, args, says):
    if '--named' in args:
        empty = tmp_path / 'empty.yaml'
        empty.write_text('key: finger.radius\nvalues: []\n')
        args = ('--named', str(empty))
    elif not args[0].startswith('finger'):
        args = ('finger.radius=0.005', *args)
    proc = _sweep(*args, '--out', str(tmp_path / 'out'))
    assert says in _one_error_line(proc)
    assert not (tmp_path / 'out').exists()


def test_out_does_not_overwrite_a_users_own_sweep_md(tmp_path):
    out = tmp_path / 'mine'
    out.mkdir()
    (out / 'sweep.md').write_text('my notes\n')
    proc = _sweep('finger.radius=0.005', '--law', 'switch', '--set', 'duration=0.2',
                  '--out', str(out))
    line = _one_error_line(proc)
    assert '.ethd-run' in line and 'sweep.md' in line, line
    assert (out / 'sweep.md').read_text() == 'my notes\n'
    assert sorted(p.name for p in out.iterdir()) == ['sweep.md']


def test_out_written_by_a_sweep_is_replaced_by_the_next(tmp_path):
    out = tmp_path / 'out'
    for _ in range(2):
        proc = _sweep('finger.radius=0.005', '--law', 'switch', '--set', 'duration=0.2',
                      '--workers', '1', '--out', str(out))
        assert proc.returncode == 0, proc.stderr
    assert (out / '.ethd-run').is_file() and (out / 'sweep.md').is_file()


def test_out_on_a_read_only_directory_is_one_line(tmp_path):
    target = unwritable(tmp_path, 'ethd_sweep_test_out')
    proc = _sweep('finger.radius=0.005', '--law', 'switch', '--set', 'duration=0.2',
                  '--out', str(target))
    assert str(target) in _one_error_line(proc)


@pytest.mark.parametrize('named, mine', [('zwidth', 'zwidth.md'),
                                         ('radius_estimate', 'radius_study.md')])
def test_named_studies_do_not_overwrite_a_users_own_files(tmp_path, named, mine):
    out = tmp_path / 'mine'
    out.mkdir()
    (out / mine).write_text('my notes\n')
    line = _one_error_line(_sweep('--named', named, '--out', str(out)))
    assert '.ethd-run' in line and mine in line, line
    assert (out / mine).read_text() == 'my notes\n'
    line = _one_error_line(_sweep('--named', named, '--workers', '0', '--out', str(out)))
    assert '--workers 0' in line, line
