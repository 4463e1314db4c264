"""
``ethd soak``, ``bench``, ``smoke`` and ``view`` stop on SIGINT and SIGTERM, within 5 s.

They exit 130 / 143, nothing left running, what is finished kept.

Each command runs as a real process in a session of its own; once what it starts is up (its
nodes seen in the ROS graph), it gets Ctrl-C (SIGINT to the process group, as a terminal
sends it) or SIGTERM (to ``ethd`` alone, as ``kill PID`` or a process manager sends it). Then
within :data:`WITHIN` s ``ethd`` has exited with 128 + the signal and no process of the group
is left. ``ethd up``, ``sweep`` and ``teleop`` have theirs (``test_up_signals.py``,
``test_sweep_cli.py``, ``test_teleop_tmux.py``).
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
#: s from the signal to ``ethd``'s exit with nothing of its group left
WITHIN = 5.0
GRAPH = {'ethd_sim', 'ethd_ring_driver', 'ethd_estimator', 'ethd_controller',
         'ethd_virtual_env'}
SIGNALS = [pytest.param(signal.SIGINT, True, id='ctrl-c'),
           pytest.param(signal.SIGTERM, False, id='sigterm')]
#: and a closed terminal: SIGHUP to the process group, exit 129
HANG_UP = pytest.param(signal.SIGHUP, True, id='hang-up')


def _wait_for_nodes(proc: subprocess.Popen, names: set[str], log: Path, any_of: bool = False,
                    timeout: float = 90.0) -> None:
    """Until ``names`` (or, ``any_of``, one of them) are in the graph."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        probe = rclpy.create_node('ethd_test_command_signals', context=context)
        end = time.monotonic() + timeout
        while True:
            seen = names & set(probe.get_node_names())
            if seen and (any_of or seen == names):
                break
            assert proc.poll() is None and time.monotonic() < end, log.read_text()[-2000:]
            time.sleep(0.1)
        probe.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def _stop(proc: subprocess.Popen, sig: int, to_group: bool, log: Path) -> int:
    """Send ``sig``; the exit code, once ``ethd`` and its whole group are gone."""
    try:
        (os.killpg if to_group else os.kill)(proc.pid, sig)
        t0 = time.monotonic()
        try:
            rc = proc.wait(timeout=WITHIN)
        except subprocess.TimeoutExpired:
            raise AssertionError(f'still running {WITHIN} s after {sig.name}: '
                                 f'{log.read_text()[-2000:]}') from None
        while group_alive(proc.pid) and time.monotonic() - t0 < WITHIN:
            time.sleep(0.05)
        assert not group_alive(proc.pid), f'processes left running after {sig.name}'
        return rc
    finally:
        if group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def _ethd(args: list[str], log: Path, env: dict[str, str] | None = None) -> subprocess.Popen:
    with log.open('w') as f:
        return subprocess.Popen([sys.executable, '-m', 'ethd_tools.cli', *args], stdout=f,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, cwd=ROOT,
                                start_new_session=True, env=env)


def _check(rc: int, sig: int, log: Path) -> str:
    text = log.read_text()
    assert rc == 128 + sig, text[-2000:]
    assert 'Traceback' not in text, text[-2000:]
    return text


@pytest.mark.parametrize('sig, to_group', SIGNALS)
def test_soak(tmp_path, sig, to_group):
    log, out = tmp_path / 'ethd.log', tmp_path / 'soak'
    proc = _ethd(['soak', '--minutes', '1', '--out', str(out)], log)
    _wait_for_nodes(proc, GRAPH, log)
    time.sleep(1.0)
    text = _check(_stop(proc, sig, to_group, log), sig, log)
    bag = out / 'fig12_smooth' / 'bag'
    assert (bag / 'metadata.yaml').is_file(), text  # the recorder closed the bag
    assert f'ethd soak: interrupted; the bag so far and the logs are in {out}' in text


@pytest.mark.parametrize('sig, to_group', SIGNALS)
def test_soak_faults(tmp_path, sig, to_group):
    log, out = tmp_path / 'ethd.log', tmp_path / 'soak'
    proc = _ethd(['soak', '--faults', '--minutes', '1', '--out', str(out)], log)
    _wait_for_nodes(proc, GRAPH, log)
    time.sleep(1.0)
    text = _check(_stop(proc, sig, to_group, log), sig, log)
    assert (out / 'fig12_smooth' / 'bag' / 'metadata.yaml').is_file(), text
    assert f'ethd soak: interrupted; the bag so far and the logs are in {out}' in text


def test_a_second_sigterm_while_it_stops(tmp_path):
    """A second SIGTERM while the nodes stop must not leave the ones not yet stopped."""
    log, out = tmp_path / 'ethd.log', tmp_path / 'soak'
    proc = _ethd(['soak', '--minutes', '1', '--out', str(out)], log)
    _wait_for_nodes(proc, GRAPH, log)
    time.sleep(1.0)
    os.kill(proc.pid, signal.SIGTERM)
    time.sleep(0.05)  # ethd is stopping the first node
    _check(_stop(proc, signal.SIGTERM, False, log), signal.SIGTERM, log)


def test_the_fault_soaks_cpu_hogs_end_with_it(tmp_path):
    """Stopped during its CPU hog fault, the soak's busy processes end with it."""
    log = tmp_path / 'hog.log'
    code = ('from ethd_tools.soak_faults import Injector\n'
            "Injector([], None).run('CPU hog', 30)\n")
    with log.open('w') as f:
        proc = subprocess.Popen([sys.executable, '-c', code], stdout=f, stderr=subprocess.STDOUT,
                                start_new_session=True)
    end = time.monotonic() + 30
    while len(_children(proc.pid)) < 2:
        assert proc.poll() is None and time.monotonic() < end, log.read_text()
        time.sleep(0.1)
    rc = _stop(proc, signal.SIGINT, False, log)
    assert rc != 0


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid``."""
    out = []
    for p in Path('/proc').iterdir():
        try:
            stat = (p / 'stat').read_text()
        except OSError:
            continue
        if p.name.isdigit() and int(stat.rsplit(')', 1)[1].split()[1]) == pid:
            out.append(int(p.name))
    return out


@pytest.mark.parametrize('sig, to_group', SIGNALS)
def test_bench_realtime(tmp_path, sig, to_group):
    log = tmp_path / 'ethd.log'
    proc = _ethd(['bench', '--realtime', '--duration', '3'], log)
    _wait_for_nodes(proc, GRAPH, log)
    time.sleep(1.0)
    text = _check(_stop(proc, sig, to_group, log), sig, log)
    assert 'ethd bench: interrupted; the runs so far (bags, logs) are in /' in text, text


@pytest.mark.parametrize('sig, to_group', [*SIGNALS, HANG_UP])
def test_smoke(tmp_path, sig, to_group):
    log = tmp_path / 'ethd.log'
    proc = _ethd(['smoke', '--timeout', '60'], log)
    _wait_for_nodes(proc, GRAPH, log, any_of=True)  # while it waits for the others
    _check(_stop(proc, sig, to_group, log), sig, log)


@pytest.mark.parametrize('sig, to_group', [*SIGNALS, HANG_UP])
def test_view(tmp_path, display, sig, to_group):
    log = tmp_path / 'ethd.log'
    proc = _ethd(['view'], log, dict(os.environ, DISPLAY=display))
    _wait_for_nodes(proc, {'ethd_view'}, log)
    time.sleep(1.0)
    _check(_stop(proc, sig, to_group, log), sig, log)
