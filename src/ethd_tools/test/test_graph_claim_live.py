"""
One graph per namespace, also when two runs start together; a mixed run does not pass.

Two ``ethd experiment --lockstep`` started 1 s apart on one ROS domain and namespace used to
both pass the start-up look (neither had started anything yet); the first then exited 0 with
every tick INVALID (more than one publisher). Now each run claims the namespace before it
looks (``ethd_bringup.graph_claim``): the second refuses, or a run fails with one clear line;
none exits 0 without a valid tick. A source that appears while a graph runs (here a bare
publisher on ``/joint_states``) stops the run with exit 1.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from proc_helpers import group_alive
from sensor_msgs.msg import JointState

from ethd_bringup.process import graph_watcher

ROOT = Path(__file__).resolve().parents[3]


def _ethd(*args: str, log: Path) -> subprocess.Popen:
    with log.open('w') as f:
        return subprocess.Popen([sys.executable, '-m', 'ethd_tools.cli', *args], stdout=f,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, cwd=ROOT,
                                start_new_session=True)


def _finish(proc: subprocess.Popen, timeout: float) -> int:
    try:
        return proc.wait(timeout)
    finally:
        if group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def test_two_runs_started_a_second_apart(tmp_path):
    runs = []
    for i in range(2):
        out, log = tmp_path / f'run{i}', tmp_path / f'run{i}.log'
        runs.append((_ethd('experiment', '--lockstep', 'fig12_smooth', '--set', 'duration=1.5',
                           '--out', str(out), log=log), out, log))
        if i == 0:
            time.sleep(1.0)
    codes = [_finish(p, 150) for p, _, _ in runs]
    texts = [log.read_text() for _, _, log in runs]
    assert codes != [0, 0], texts
    for code, (_, out, _), text in zip(codes, runs, texts):
        if code == 0:  # a run that passed saw the law at work
            by = json.loads((out / 'fig12_smooth' / 'metrics.json').read_text())
            assert by['ticks_by_status']['OK'] > 0, text
        else:
            errors = [ln for ln in text.splitlines() if ln.startswith('ethd experiment: error')]
            assert len(errors) == 1, text
            assert 'another ETHD graph runs' in errors[0] or 'another source' in errors[0] \
                or 'no valid tick' in errors[0], text
    # the usual outcome: the second sees the first's claim and refuses, nothing written
    if codes[0] == 0:
        assert codes[1] == 2, texts
        # what it saw first: the claim, a node, or a publisher of the graph's topics (endpoint
        # discovery can come before the nodes' names and the claim on a slow machine)
        seen = ('claim of pid', 'node /ethd_', 'publisher on /')
        assert any(s in texts[1] for s in seen), texts
        assert not (runs[1][1] / 'fig12_smooth').exists()


def test_a_source_that_appears_while_it_runs_stops_the_run(tmp_path):
    log = tmp_path / 'up.log'
    sim_log = tmp_path / 'out' / 'fig12_smooth' / 'logs' / 'sim.log'
    proc = _ethd('up', 'fig12_smooth', '--lockstep', '--set', 'duration=60', '--out',
                 str(tmp_path / 'out'), log=log)
    try:
        deadline = time.monotonic() + 90
        while not (sim_log.exists() and 'graph connected' in sim_log.read_text()):
            assert time.monotonic() < deadline and proc.poll() is None, log.read_text()
            time.sleep(0.1)
        with graph_watcher('ethd_test_second_source') as node:
            pub = node.create_publisher(JointState, '/joint_states', 10)
            t0 = time.monotonic()
            while proc.poll() is None and time.monotonic() - t0 < 20:
                time.sleep(0.1)
            took = time.monotonic() - t0
            pub.destroy()
    finally:
        code = _finish(proc, 30)
    text = log.read_text()
    assert code == 1, text
    assert took < 10, text
    [line] = [ln for ln in text.splitlines() if ln.startswith('ethd up: error')]
    assert "another source publishes in namespace '/'" in line
    assert 'more than one publisher on /joint_states (2)' in line
