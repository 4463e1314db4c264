"""
``ethd teleop`` in a real terminal: a detached tmux session over a real-time interactive graph.

The keys go in with ``tmux send-keys``; the sim's finger target is read from its
``ethd/finger_truth`` (the ``reference`` field), the control mode back from the controller's
parameter service, and the screen with ``tmux capture-pane``.
"""

import functools
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from spin import spin_until

from ethd_bringup.graph_run import prepare, start_graph
from ethd_bringup.process import stop_all
from ethd_msgs.msg import FingerTruth
from ethd_ros.node_main import make_executor
from ethd_tools.param_client import ParamClient

pytestmark = pytest.mark.skipif(shutil.which('tmux') is None, reason='tmux not installed')
SESSION = f'ethd_teleop_test_{os.getpid()}'
ROOT = Path(__file__).resolve().parents[3]


def _tmux(*args):
    return subprocess.run(['tmux', *args], check=True, capture_output=True, text=True).stdout


def _env_args() -> list[str]:
    """The ``tmux -e`` arguments: this environment (ROS domain, localhost discovery)."""
    return [arg for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'PYTHONPATH',
                          'AMENT_PREFIX_PATH', 'LD_LIBRARY_PATH', 'PATH') if k in os.environ
            for arg in ('-e', f'{k}={os.environ[k]}')]


def _session_gone(timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if SESSION not in subprocess.run(['tmux', 'ls'], capture_output=True,
                                         text=True).stdout:
            return True
        time.sleep(0.2)
    return False


@pytest.fixture
def live(tmp_path, request):
    extra = ' '.join(getattr(request, 'param', []))
    rclpy.init()
    _, d = prepare('interactive', tmp_path, 'realtime', [],
                   {'ethd_sim': {'interactive': True, 'exit_when_done': False}}, record=False,
                   deployment='composed')
    procs = start_graph(d, 'realtime', record=False, deployment='composed')
    node = rclpy.create_node('ethd_test_teleop')
    ex = make_executor()
    ex.add_node(node)
    truth = []
    node.create_subscription(FingerTruth, '/ethd/finger_truth', truth.append,
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT))
    # the same environment (ROS domain, localhost discovery) as this process
    cmd = (f'cd {ROOT} && exec {sys.executable} -m ethd_tools.cli teleop {extra} '
           f'2>{tmp_path / "teleop.err"}')
    _tmux('new-session', '-d', '-s', SESSION, '-x', '120', '-y', '30', *_env_args(), cmd)

    spin = functools.partial(spin_until, ex)
    try:
        yield node, ex, truth, spin, tmp_path
    finally:
        subprocess.run(['tmux', 'kill-session', '-t', SESSION], capture_output=True)
        node.destroy_node()
        stop_all(procs)
        rclpy.try_shutdown()


def _screen():
    return _tmux('capture-pane', '-p', '-t', SESSION)


@pytest.mark.flaky(reruns=1, reruns_delay=2)
def test_teleop_keys_move_the_sims_target_and_flip_the_mode(live):
    node, ex, truth, spin, tmp = live

    def ref():
        return (truth[-1].reference.x, truth[-1].reference.y) if truth else None
    assert spin(60.0, lambda: ref() is not None), 'the sim did not start'
    assert spin(30.0, lambda: 'target: x' in _screen()), _screen()
    x0, y0 = ref()
    assert (x0, y0) == pytest.approx((-0.030, 0.42), abs=1e-6)
    _tmux('send-keys', '-t', SESSION, 'Right', 'Right', 'Up')
    assert spin(10.0, lambda: ref() == pytest.approx((x0 + 0.010, y0 + 0.005), abs=1e-6)), \
        (ref(), _screen())
    _tmux('send-keys', '-t', SESSION, 'Space')  # push 5 mm beyond the wall at x = 15 mm
    assert spin(10.0, lambda: ref() == pytest.approx((0.020, y0 + 0.005), abs=1e-6)), ref()
    assert spin(5.0, lambda: '[pushing]' in _screen()), _screen()
    _tmux('send-keys', '-t', SESSION, 'Space')  # release
    assert spin(10.0, lambda: ref() == pytest.approx((x0 + 0.010, y0 + 0.005), abs=1e-6))
    pc = ParamClient(node, 'ethd_controller', executor=ex)
    assert pc.get(['control_mode']) == {'control_mode': 'switch'}
    _tmux('send-keys', '-t', SESSION, 'm')
    assert spin(15.0, lambda: 'control mode: smooth' in _screen()), _screen()
    assert pc.get(['control_mode']) == {'control_mode': 'smooth'}
    assert 'controller status: ' in _screen()
    _tmux('send-keys', '-t', SESSION, 'q')
    end = time.monotonic() + 10.0
    while time.monotonic() < end and SESSION in subprocess.run(
            ['tmux', 'ls'], capture_output=True, text=True).stdout:
        time.sleep(0.2)
    assert SESSION not in subprocess.run(['tmux', 'ls'], capture_output=True, text=True).stdout
    assert 'Traceback' not in (tmp / 'teleop.err').read_text()


@pytest.mark.parametrize('live', [['--step', '0.05']], indirect=True)
@pytest.mark.flaky(reruns=1, reruns_delay=2)
def test_teleop_target_stays_in_the_workspace(live):
    """Arrows past the workspace's edge stop on it: the sim takes it, the screen shows it."""
    from ethd_device.device import WORKSPACE_X, WORKSPACE_Y
    node, ex, truth, spin, tmp = live

    def ref():
        return (truth[-1].reference.x, truth[-1].reference.y) if truth else None
    assert spin(60.0, lambda: ref() is not None), 'the sim did not start'
    assert spin(30.0, lambda: 'target: x' in _screen()), _screen()
    # from (-30, 420) mm by 50 mm steps: x 20, 70, 120 -> 100; y 470, 520, 570 -> 520
    _tmux('send-keys', '-t', SESSION, 'Right', 'Right', 'Right', 'Up', 'Up', 'Up')
    edge = (WORKSPACE_X[1], WORKSPACE_Y[1])
    assert spin(15.0, lambda: ref() == pytest.approx(edge, abs=1e-9)), (ref(), _screen())
    assert spin(5.0, lambda: 'target: x  +100.00 mm  y  +520.00 mm' in _screen()), _screen()
    assert 'workspace edge' in _screen(), _screen()
    _tmux('send-keys', '-t', SESSION, 'Left')
    assert spin(10.0, lambda: ref() == pytest.approx((0.05, 0.52), abs=1e-9)), ref()
    _tmux('send-keys', '-t', SESSION, 'q')
    assert _session_gone(10.0)
    assert 'Traceback' not in (tmp / 'teleop.err').read_text()


def _alone(tmp_path: Path, trial: int) -> tuple[Path, Path]:
    """``ethd teleop`` in tmux with no graph; (its stderr file, its exit code file)."""
    err, rc = tmp_path / f'teleop{trial}.err', tmp_path / f'teleop{trial}.rc'
    cmd = (f'cd {ROOT} && {sys.executable} -m ethd_tools.cli teleop 2>{err}; '
           f'echo $? > {rc}')
    _tmux('new-session', '-d', '-s', SESSION, '-x', '120', '-y', '30', *_env_args(), cmd)
    end = time.monotonic() + 60.0
    while time.monotonic() < end and 'target: waiting for the sim' not in _screen():
        time.sleep(0.2)
    assert 'target: waiting for the sim' in _screen(), _screen()
    time.sleep(0.5)
    return err, rc


def _teleop_pid() -> int:
    """The pid of the teleop process: the child of the pane's shell."""
    shell = _tmux('display-message', '-p', '-t', SESSION, '#{pane_pid}').strip()
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if fields[1] == shell:
            return int(stat.parent.name)
    raise AssertionError('no teleop process under the tmux pane')


@pytest.mark.parametrize('how', ['q', 'C-c', 'SIGTERM', 'SIGHUP'])
def test_teleop_without_a_graph_quits_cleanly(tmp_path, how):
    """Key q or Ctrl-C / SIGTERM / SIGHUP: exit 0 / 143 / 129, never SIGABRT (134)."""
    want = {'q': 0, 'C-c': 0, 'SIGTERM': 143, 'SIGHUP': 129}[how]
    try:
        for trial in range(3):
            err, rc = _alone(tmp_path, trial)
            if how in ('q', 'C-c'):
                _tmux('send-keys', '-t', SESSION, how)
            else:
                os.kill(_teleop_pid(), getattr(signal, how))
            assert _session_gone(10.0), _screen()
            text = err.read_text()
            assert rc.read_text().strip() == str(want), (trial, rc.read_text(), text)
            assert 'terminate called' not in text and 'Traceback' not in text, text
    finally:
        subprocess.run(['tmux', 'kill-session', '-t', SESSION], capture_output=True)
