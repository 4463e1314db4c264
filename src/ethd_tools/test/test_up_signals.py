"""
``ethd up`` stopped by a signal: the graph stops cleanly, no FATAL, no traceback, nothing left.

Real processes in a session of their own: Ctrl-C (SIGINT to the process group, as a terminal
sends it) ends ``ethd up --interactive`` with exit 0 and a lockstep ``ethd up`` with 130
(the bag kept); SIGTERM to ``ethd`` alone (``kill PID``) ends either, and ``ethd experiment``,
with 143. Every node's log and ``ethd``'s own output are free of FATAL lines, tracebacks and
"Unknown child".
"""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from proc_helpers import group_alive
import pytest
import rclpy

ROOT = Path(__file__).resolve().parents[3]
NODES = {'ethd_sim', 'ethd_ring_driver', 'ethd_estimator', 'ethd_controller',
         'ethd_virtual_env'}
BAD = ('FATAL', 'Traceback', 'Unknown child', 'has died')


def _wait_for_graph(proc: subprocess.Popen, timeout: float = 90.0) -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        probe = rclpy.create_node('ethd_test_up_signals', context=context)
        end = time.monotonic() + timeout
        while time.monotonic() < end and proc.poll() is None:
            if NODES <= set(probe.get_node_names()):
                break
            time.sleep(0.3)
        else:
            pytest.fail(f'the graph did not come up (ethd up: {proc.poll()})')
        probe.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


@pytest.mark.parametrize('args, sig, to_group, code', [
    (('up', '--interactive'), signal.SIGINT, True, 0),
    (('up', '--interactive'), signal.SIGTERM, False, 143),
    (('up', 'fig12_smooth'), signal.SIGINT, True, 130),
    (('experiment', 'fig12_smooth'), signal.SIGTERM, False, 143),
])
def test_up_stops_cleanly_on_a_signal(tmp_path, args, sig, to_group, code):
    out = tmp_path / 'out'
    log = tmp_path / 'ethd.log'
    with open(log, 'w') as f:
        proc = subprocess.Popen([sys.executable, '-m', 'ethd_tools.cli', *args,
                                 '--out', str(out)], stdout=f, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, cwd=ROOT, start_new_session=True)
    try:
        _wait_for_graph(proc)
        time.sleep(1.5)
        assert proc.poll() is None, log.read_text()
        if to_group:
            os.killpg(proc.pid, sig)
        else:
            os.kill(proc.pid, sig)
        t0 = time.monotonic()
        rc = proc.wait(timeout=5.0)
        while group_alive(proc.pid) and time.monotonic() - t0 < 5.0:
            time.sleep(0.05)
        assert not group_alive(proc.pid), 'processes left running'
    finally:
        if group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    text = log.read_text()
    assert rc == code, text
    logs = {p.name: p.read_text(errors='replace') for p in out.rglob('*.log')}
    assert logs, f'no node logs under {out}'
    for name, body in [('ethd up', text), *logs.items()]:
        for bad in BAD:
            assert bad not in body, f'{name}: {bad}: {body[-1500:]}'
