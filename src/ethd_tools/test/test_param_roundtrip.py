"""
``ethd param dump`` of every node loads back: as ``--params-file`` of a fresh node, all accepted.

Real processes and the standard parameter services: each of the five executables is started,
its parameters dumped (``ethd param dump``, the ``ros2 param dump`` layout), the node stopped,
started again with the dump as its parameters file, and dumped again: the node starts (a value
it refused would stop it with the reason) and every value is the same.
"""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys
import time

import pytest
import yaml

from ethd_bringup.process import start

ROOT = Path(__file__).resolve().parents[3]
NODES = [('ethd_controller', 'controller'), ('ethd_estimator', 'estimator'),
         ('ethd_virtual_env', 'virtual_env'), ('ethd_ring_driver', 'ring_driver'),
         ('ethd_sim', 'sim')]


def _dump(node: str, deadline: float) -> str:
    while True:
        proc = subprocess.run([sys.executable, '-m', 'ethd_tools.cli', 'param', 'dump', node,
                               '--timeout', '2'], capture_output=True, text=True, cwd=ROOT,
                              timeout=30)
        if proc.returncode == 0 and 'ros__parameters' in proc.stdout:
            return proc.stdout
        if time.monotonic() > deadline:
            pytest.fail(f'no dump of {node}: {proc.stderr}')
        time.sleep(0.5)


@pytest.mark.parametrize('pkg, exe', NODES)
def test_dump_loads_back(tmp_path, pkg, exe):
    node = f'/{pkg}'
    first = start(pkg, exe, [], tmp_path / 'logs1')
    try:
        dumped = _dump(node, time.monotonic() + 60)
    finally:
        assert first.stop() == 0, first.tail(5)
    params = tmp_path / 'dump.yaml'
    params.write_text(dumped)
    again = start(pkg, exe, ['--ros-args', '--params-file', str(params)], tmp_path / 'logs2')
    try:
        second = _dump(node, time.monotonic() + 60)
        assert again.proc.poll() is None, again.tail(5)
    finally:
        assert again.stop() == 0, again.tail(5)
    a, b = yaml.safe_load(dumped), yaml.safe_load(second)
    assert a == b
    assert 'Traceback' not in again.tail(50), again.tail(5)
    assert os.path.getsize(params) > 100
