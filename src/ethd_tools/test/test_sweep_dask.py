"""
``ethd sweep --scheduler``: a Dask scheduler and two workers, each a process on 127.0.0.1.

They give the same ``sweep.md`` as the local pool; a worker killed mid-sweep loses only its
run (the scheduler runs it again on the other) and the sweep completes; Ctrl-C stops the
sweep and keeps the runs done, the cluster left running. A few short runs (1 s simulated).
"""

from __future__ import annotations

from collections.abc import Iterator
import os
from pathlib import Path
import signal
import socket
import subprocess
import sys
import time

from proc_helpers import group_alive
import pytest

ROOT = Path(__file__).resolve().parents[3]
GRID = ['finger.radius=0.005,0.006,0.007,0.008,0.009,0.010', '--law', 'switch',
        '--set', 'duration=1']


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _start(args: list[str], log: Path) -> subprocess.Popen:
    with open(log, 'w') as f:
        return subprocess.Popen([sys.executable, '-m', *args], stdout=f,
                                stderr=subprocess.STDOUT, cwd=ROOT, start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    if group_alive(proc.pid):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


@pytest.fixture
def cluster(tmp_path: Path) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """A scheduler and two workers (one thread each, no nanny: a kill is a loss)."""
    from distributed import Client
    addr = f'tcp://127.0.0.1:{_free_port()}'
    procs = [_start(['dask', 'scheduler', '--host', '127.0.0.1', '--port',
                     addr.rsplit(':', 1)[1], '--no-dashboard'], tmp_path / 'scheduler.log')]
    try:
        workers = [_start(['dask', 'worker', addr, '--nthreads', '1', '--no-nanny',
                           '--no-dashboard', '--name', f'w{i}'], tmp_path / f'worker{i}.log')
                   for i in range(2)]
        procs += workers
        with Client(addr, timeout=30, set_as_default=False) as client:
            client.wait_for_workers(2, timeout=60)
        yield addr, workers
    finally:
        for p in procs:
            _stop(p)


def _sweep(out: Path, *extra: str, log: Path | None = None) -> subprocess.Popen:
    return _start(['ethd_tools.cli', 'sweep', *GRID, '--out', str(out), *extra],
                  log or out.with_suffix('.log'))


def _lines(path: Path) -> int:
    return len(path.read_text().splitlines()) if path.is_file() else 0


def test_cluster_sweep_equals_local_and_survives_a_killed_worker(tmp_path, cluster):
    addr, workers = cluster
    local = _sweep(tmp_path / 'local', '--workers', '1')
    assert local.wait(timeout=120) == 0, (tmp_path / 'local.log').read_text()
    from distributed import Client
    out = tmp_path / 'dask'
    proc = _sweep(out, '--scheduler', addr)
    try:
        with Client(addr, timeout=30, set_as_default=False) as client:
            w0 = next(a for a, w in client.scheduler_info()['workers'].items()
                      if w['name'] == 'w0')
            end = time.monotonic() + 120.0
            # w0 has a run in flight after one run finished: it dies in the middle of a run
            while not (client.processing([w0])[w0] and _lines(out / 'sweep_results.jsonl'))\
                    and proc.poll() is None and time.monotonic() < end:
                time.sleep(0.02)
            assert proc.poll() is None, 'the sweep ended before a worker could be killed'
            assert client.processing([w0])[w0]
            workers[0].kill()   # SIGKILL: its run in flight is lost with it
        assert 1 <= _lines(out / 'sweep_results.jsonl') < 6
        workers[0].wait()
        assert proc.wait(timeout=120) == 0, (tmp_path / 'dask.log').read_text()
    finally:
        _stop(proc)
    assert (out / 'sweep.md').read_text() == (tmp_path / 'local' / 'sweep.md').read_text()
    assert _lines(out / 'sweep_results.jsonl') == 6
    text = (tmp_path / 'dask.log').read_text()
    assert text.startswith('sweep finger.radius: 6 runs on 2 workers: about '), text
    assert f'(the cluster at {addr})' in text.splitlines()[0]


def test_ctrl_c_stops_a_cluster_sweep_and_resume_finishes_it(tmp_path, cluster):
    addr, workers = cluster
    out = tmp_path / 'dask'
    proc = _sweep(out, '--scheduler', addr)
    try:
        results = out / 'sweep_results.jsonl'
        end = time.monotonic() + 120.0
        while _lines(results) < 1 and proc.poll() is None and time.monotonic() < end:
            time.sleep(0.05)
        assert proc.poll() is None, 'the sweep ended before the signal'
        os.killpg(proc.pid, signal.SIGINT)
        assert proc.wait(timeout=10) == 130
    finally:
        _stop(proc)
    assert all(w.poll() is None for w in workers), "the cluster is not the sweep's to stop"
    kept = _lines(out / 'sweep_results.jsonl')
    assert 1 <= kept < 6
    assert f'Interrupted: {kept} of 6 runs finished' in (out / 'sweep.md').read_text()
    again = _sweep(out, '--scheduler', addr, '--resume', log=tmp_path / 'again.log')
    assert again.wait(timeout=120) == 0, (tmp_path / 'again.log').read_text()
    assert _lines(out / 'sweep_results.jsonl') == 6   # only the rest ran
    md = (out / 'sweep.md').read_text()
    assert 'Interrupted' not in md and md.count('| switch |') == 6
