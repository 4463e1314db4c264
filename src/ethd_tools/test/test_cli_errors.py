"""
Bad input to ``ethd`` ends in one line on stderr and exit 2 (a refusal by a node: exit 1).

Real processes: ``ethd up`` / ``experiment`` / ``teleop`` with a namespace ROS refuses,
``ethd up --out`` where nothing can be written, ``ethd param`` against a bad node name and
against a running controller that refuses the value.
"""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from proc_helpers import unwritable
import pytest

ROOT = Path(__file__).resolve().parents[3]
BAD_NAMESPACES = ['..', 'a b', '1abc', 'a-b', '~x', 'a//b']


def _ethd(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    """``ethd ARGS`` in a session of its own; the whole group is killed at ``timeout``."""
    cmd = [sys.executable, '-m', 'ethd_tools.cli', *args]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            stdin=subprocess.DEVNULL, cwd=ROOT, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def _one_line(proc: subprocess.CompletedProcess, code: int) -> str:
    assert proc.returncode == code, (proc.returncode, proc.stdout, proc.stderr)
    assert 'Traceback' not in proc.stderr + proc.stdout, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    return lines[0]


@pytest.mark.parametrize('ns', BAD_NAMESPACES)
def test_up_refuses_a_bad_namespace_in_one_line(tmp_path, ns):
    proc = _ethd('up', 'fig09_switch', '--out', str(tmp_path / 'out'), '--namespace', ns)
    line = _one_line(proc, 2)
    assert line.startswith('ethd up: error: --namespace ') and repr(ns) in line, line
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('cmd', [('experiment', 'fig09_switch', '--out', 'OUT'),
                                 ('up', '--interactive', '--out', 'OUT'),
                                 ('teleop',)])
def test_other_commands_refuse_a_bad_namespace(tmp_path, cmd):
    args = [str(tmp_path / 'out') if a == 'OUT' else a for a in cmd]
    line = _one_line(_ethd(*args, '--namespace', 'a-b'), 2)
    assert '--namespace' in line, line


def test_up_out_where_nothing_can_be_written_is_one_line(tmp_path):
    target = unwritable(tmp_path, 'ethd_up_test_out')
    line = _one_line(_ethd('up', 'fig09_switch', '--out', str(target)), 2)
    assert line.startswith('ethd up: error: ') and str(target) in line, line


@pytest.mark.parametrize('node', ['a b', '1abc', 'a-b', 'a//b'])
def test_param_refuses_a_bad_node_name(node):
    line = _one_line(_ethd('param', 'set', node, 'alpha', '1.0', '--timeout', '1'), 2)
    assert line.startswith('ethd param: error: node ') and 'not a valid ROS node name' in line


def test_param_with_no_such_node_is_one_line():
    line = _one_line(_ethd('param', 'get', 'ethd_nobody', 'alpha', '--timeout', '1'), 2)
    assert 'not found' in line, line


@pytest.fixture
def controller(tmp_path):
    """A controller node of its own (process group of its own), its parameters answering."""
    exe = None
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if (Path(prefix) / 'lib' / 'ethd_controller' / 'controller').is_file():
            exe = str(Path(prefix) / 'lib' / 'ethd_controller' / 'controller')
            break
    if exe is None:
        pytest.skip('ethd_controller is not installed (run make setup)')
    with open(tmp_path / 'controller.err', 'w') as err:
        proc = subprocess.Popen([exe], stdout=subprocess.DEVNULL, stderr=err,
                                start_new_session=True)
    try:
        end = time.monotonic() + 60.0
        while time.monotonic() < end:
            if _ethd('param', 'get', 'ethd_controller', 'alpha', '--timeout', '2'
                     ).returncode == 0:
                break
        else:
            pytest.fail('the controller did not answer')
        yield
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def test_param_set_refusals_exit_1_with_one_line(controller):
    for args, says in ((('alpha', '-1.0'), 'out of range'),
                       (('alpha', 'abc'), 'type'),
                       (('control_mode', 'bogus'), 'not one of'),
                       (('nosuch', '1'), "/ethd_controller has no parameter 'nosuch'")):
        proc = _ethd('param', 'set', 'ethd_controller', *args)
        line = _one_line(proc, 1)
        assert line.startswith('Setting parameter failed: ') and says in line, line
        assert proc.stdout == ''
    ok = _ethd('param', 'set', 'ethd_controller', 'alpha', '50.0')
    assert ok.returncode == 0 and ok.stdout.strip() == 'Set parameter successful', ok
    line = _one_line(_ethd('param', 'get', 'ethd_controller', 'nosuch'), 1)
    assert line == "Parameter 'nosuch' not set", line
