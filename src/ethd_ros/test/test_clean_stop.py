"""
Ctrl-C of a node: exit 0 within 2 s, no FATAL line, no traceback.

The five executables (and the composed process) are started as ``ethd run PKG EXE`` would start
them, each in a process group of its own as a terminal does; once they have found each other
(every node under its fixed name, in '/') they get SIGINT (or SIGTERM) to the group. Before the
fix, the EventsExecutor logged the KeyboardInterrupt raised inside a callback as ``[FATAL] ...
Exception in '...' callback``, and callbacks published on a context rclpy's own handler had shut
down.
"""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import tempfile
import time

import pytest

#: the five node executables of the graph
NODES = [('ethd_sim', 'sim'), ('ethd_ring_driver', 'ring_driver'),
         ('ethd_estimator', 'estimator'), ('ethd_controller', 'controller'),
         ('ethd_virtual_env', 'virtual_env')]
#: their node names
NODE_NAMES = ['ethd_sim', 'ethd_ring_driver', 'ethd_estimator', 'ethd_controller',
              'ethd_virtual_env']
TRIALS = 3
#: s the nodes run once all are in the graph (the first messages) before the signal
RUN_S = 1.5
#: s the nodes may take to import and appear in the graph
UP_S = 60.0
#: s each stopped process may take
STOP_S = 2.0


def _executable(pkg: str, exe: str) -> str:
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        path = Path(prefix) / 'lib' / pkg / exe
        if path.is_file():
            return str(path)
    pytest.skip(f'{pkg} {exe} is not installed (run make setup)')


def _start(cmds: list[list[str]], logs: Path) -> list[tuple[str, subprocess.Popen, Path]]:
    procs = []
    for cmd in cmds:
        err = logs / f'{Path(cmd[0]).name}.{len(procs)}.err'
        with open(err, 'w') as f:
            procs.append((Path(cmd[0]).name, subprocess.Popen(
                cmd, stdout=subprocess.DEVNULL, stderr=f, start_new_session=True), err))
    return procs


def _wait_up(names: list[str], procs: list[tuple[str, subprocess.Popen, Path]]) -> None:
    """Wait until every node is in the ROS graph under its fixed name, in '/', then a bit."""
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        probe = rclpy.create_node('ethd_test_clean_stop', context=context)
        end = time.monotonic() + UP_S
        missing = set(names)
        while missing and time.monotonic() < end:
            missing = set(names) - {n for n, ns in probe.get_node_names_and_namespaces()
                                    if ns == '/'}
            time.sleep(0.2)
        probe.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    assert not missing, (f'not up after {UP_S} s: {sorted(missing)}: '
                         + ' | '.join(e.read_text()[-300:] for _, _, e in procs))
    time.sleep(RUN_S)


def _stop_and_check(procs: list[tuple[str, subprocess.Popen, Path]], sig: int) -> list[str]:
    """Signal every group at once; the problems found (empty: all clean)."""
    problems = []
    for name, p, _ in procs:
        assert p.poll() is None, f'{name} ended before the signal'
        os.killpg(p.pid, sig)
    t0 = time.monotonic()
    for name, p, err in procs:
        try:
            rc = p.wait(timeout=max(0.1, t0 + STOP_S - time.monotonic()))
        except subprocess.TimeoutExpired:
            problems.append(f'{name}: still running {STOP_S} s after {signal.Signals(sig).name}')
            continue
        text = err.read_text()
        if rc != 0:
            problems.append(f'{name}: exit {rc}: {text[-400:]}')
        for bad in ('FATAL', 'Traceback'):
            if bad in text:
                problems.append(f'{name}: {bad} in stderr: {text[-800:]}')
    return problems


def _kill_all(procs: list[tuple[str, subprocess.Popen, Path]]) -> None:
    for _, p, _ in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_five_nodes_stop_cleanly(sig):
    cmds = [[_executable(pkg, exe)] for pkg, exe in NODES]
    problems = []
    for trial in range(TRIALS):
        with tempfile.TemporaryDirectory() as logs:
            procs = _start(cmds, Path(logs))
            try:
                _wait_up(NODE_NAMES, procs)
                problems += [f'trial {trial}: {p}' for p in _stop_and_check(procs, sig)]
            finally:
                _kill_all(procs)
    assert not problems, '\n'.join(problems)


def test_composed_process_and_sim_stop_cleanly():
    cmds = [[_executable('ethd_bringup', 'composed')], [_executable('ethd_sim', 'sim')]]
    problems = []
    for trial in range(TRIALS):
        with tempfile.TemporaryDirectory() as logs:
            procs = _start(cmds, Path(logs))
            try:
                _wait_up(NODE_NAMES, procs)
                problems += [f'trial {trial}: {p}'
                             for p in _stop_and_check(procs, signal.SIGINT)]
            finally:
                _kill_all(procs)
    assert not problems, '\n'.join(problems)
