"""
The recorder leaves the ROS graph on every way out, at once: no ``/ethd_recorder`` ghost.

A real recorder process is stopped each way (stopped as ``ethd up`` stops it, SIGINT to its
process group as a terminal's Ctrl-C, SIGTERM, SIGHUP as a closed terminal sends it, an error
at start-up, its bag's write failing under a file size limit), and an rclpy node of this test
process watches the graph: the name ``ethd_recorder`` must be gone within
:data:`GONE_WITHIN` s of the exit. The recorder runs without the graph's Fast DDS profile, on
Fast DDS's default 20 s lease, so that only a node that really left the graph passes; a
SIGKILLed recorder (no chance to leave) shows that the watch sees a ghost.
"""

from __future__ import annotations

import os
from pathlib import Path
import resource
import signal
import subprocess
import time

import pytest
from std_msgs.msg import String

from ethd_bringup.process import DDS_PROFILE_ENV, NodeProcess, find_executable, graph_watcher

#: s after the recorder's exit by which its node must have left the graph
GONE_WITHIN = 3.0
NAME = 'ethd_recorder'
#: bytes a file of the recorder may have, 'write fails': its first split's first chunk fails
LIMIT = 16_000


def _start(bag: Path, log: Path, limit: int | None = None) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k != DDS_PROFILE_ENV}  # the 20 s lease

    def pre() -> None:
        os.setsid()
        if limit is not None:  # Python ignores SIGXFSZ: a write past it fails with EFBIG
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    with log.open('w') as f:
        return subprocess.Popen([str(find_executable('ethd_tools', 'record')), '-o', str(bag),
                                 '--topics', 'ethd/test_chatter'], stdout=f,
                                stderr=subprocess.STDOUT, env=env, preexec_fn=pre)


def _present(node) -> bool:
    return NAME in {n for n, _ in node.get_node_names_and_namespaces()}


def _wait_seen(node, proc: subprocess.Popen, log: Path) -> None:
    end = time.monotonic() + 30
    while not _present(node):
        assert proc.poll() is None and time.monotonic() < end, log.read_text()
        time.sleep(0.1)


def _linger(node, since: float, limit: float) -> float:
    """Seconds the name stayed in the graph after ``since``, looking for up to ``limit`` s."""
    while _present(node) and time.monotonic() - since < limit:
        time.sleep(0.05)
    return time.monotonic() - since


@pytest.mark.parametrize('way', ['stopped', 'ctrl-c', 'sigterm', 'hang-up', 'write fails'])
def test_recorder_leaves_the_graph_when_it_stops(tmp_path, way):
    bag, log = tmp_path / 'bag', tmp_path / 'record.log'
    with graph_watcher('ethd_test_recorder_watch') as node:
        pub = node.create_publisher(String, '/ethd/test_chatter', 100)
        proc = _start(bag, log, limit=LIMIT if way == 'write fails' else None)
        try:
            _wait_seen(node, proc, log)
            end = time.monotonic() + (20 if way == 'write fails' else 1.0)
            while proc.poll() is None and time.monotonic() < end:
                pub.publish(String(data='x' * 8000))
                time.sleep(0.005)
            if way == 'stopped':
                NodeProcess('record', proc, log).stop()
            elif way == 'ctrl-c':
                os.killpg(proc.pid, signal.SIGINT)
            elif way == 'sigterm':
                proc.send_signal(signal.SIGTERM)
            elif way == 'hang-up':  # its terminal closed
                proc.send_signal(signal.SIGHUP)
            rc = proc.wait(10)
            gone = _linger(node, time.monotonic(), 10)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    text = log.read_text()
    assert gone < GONE_WITHIN, f'{NAME} still in the graph {gone:.1f} s after it exited: {text}'
    assert 'Traceback' not in text and 'FATAL' not in text, text
    if way == 'write fails':
        assert rc == 1, text
        assert 'record: error: writing' in text and 'File too large' in text, text
    else:
        assert rc == 0, text
        assert (bag / 'metadata.yaml').is_file(), text


def test_a_recorder_that_cannot_start_leaves_the_graph(tmp_path):
    bag, log = tmp_path / 'bag', tmp_path / 'record.log'
    bag.mkdir()  # exists: the recorder refuses to overwrite it, after its node was made
    with graph_watcher('ethd_test_recorder_watch') as node:
        proc = _start(bag, log)
        rc = proc.wait(30)
        gone = _linger(node, time.monotonic(), 10)
    assert rc == 2 and 'exists already' in log.read_text(), log.read_text()
    assert gone < GONE_WITHIN


def test_the_watch_sees_a_killed_recorders_ghost(tmp_path):
    """SIGKILL: the node cannot leave; it stays for the lease (20 s), so the watch can fail."""
    bag, log = tmp_path / 'bag', tmp_path / 'record.log'
    with graph_watcher('ethd_test_recorder_watch') as node:
        proc = _start(bag, log)
        try:
            _wait_seen(node, proc, log)
            proc.kill()
            proc.wait()
            stayed = _linger(node, time.monotonic(), GONE_WITHIN + 0.5)
        finally:
            if proc.poll() is None:
                proc.kill()
    assert stayed >= GONE_WITHIN
