"""
The scheduling each executable asks for by itself: SCHED_FIFO in real time, none in lockstep.

Each node is started alone, as ``ros2 run`` starts it, and its start-up log line says what it
asked for (``scheduling: SCHED_FIFO priority N``, followed by "refused" where the user may not
have real-time priority). In real time the loop (the sim, the controller) asks for 20, the
sensing chain (ring driver, estimator, virtual environment) for 10; in lockstep none asks.
"""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import time

import pytest

from ethd_bringup.process import find_executable
from ethd_ros.node_main import LOOP_PRIORITY, PRIORITY_ENV, SENSING_PRIORITY

EXPECTED = [('ethd_sim', 'sim', LOOP_PRIORITY), ('ethd_controller', 'controller', LOOP_PRIORITY),
            ('ethd_ring_driver', 'ring_driver', SENSING_PRIORITY),
            ('ethd_estimator', 'estimator', SENSING_PRIORITY),
            ('ethd_virtual_env', 'virtual_env', SENSING_PRIORITY)]
#: s a node may take to start (imports, rclpy) on a loaded machine
UP_S = 60.0


def _start_up_log(pkg: str, exe: str, timing: str, tmp_path: Path) -> str:
    """The node's log until it is up, then SIGINT."""
    # the test process's own domain (conftest.py), no priority from outside
    env = {k: v for k, v in os.environ.items() if k != PRIORITY_ENV}
    log = tmp_path / f'{exe}.{timing}.log'
    with open(log, 'w') as f:
        proc = subprocess.Popen([str(find_executable(pkg, exe)), '--ros-args', '-p',
                                 f'timing:={timing}'],
                                stdout=f, stderr=subprocess.STDOUT, env=env)
    try:
        end = time.monotonic() + UP_S
        # real time: tune_process's line once the node is built; lockstep (no such line): the
        # node's own 'timing lockstep' line from its constructor, and a second more
        want = 'scheduling:' if timing == 'realtime' else f'timing {timing}'
        while time.monotonic() < end and proc.poll() is None:
            if want in log.read_text(errors='replace'):
                time.sleep(1.0)
                break
            time.sleep(0.1)
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
    return log.read_text(errors='replace')


@pytest.mark.parametrize('pkg,exe,priority', EXPECTED, ids=[e[1] for e in EXPECTED])
def test_real_time_nodes_ask_for_their_priority(pkg, exe, priority, tmp_path):
    text = _start_up_log(pkg, exe, 'realtime', tmp_path)
    assert f'scheduling: SCHED_FIFO priority {priority} ' in text, text


@pytest.mark.parametrize('pkg,exe', [('ethd_controller', 'controller'),
                                     ('ethd_ring_driver', 'ring_driver')],
                         ids=['controller', 'ring_driver'])
def test_lockstep_nodes_ask_for_none(pkg, exe, tmp_path):
    text = _start_up_log(pkg, exe, 'lockstep', tmp_path)
    assert 'timing lockstep' in text, text
    assert 'SCHED_FIFO' not in text, text
