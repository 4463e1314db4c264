"""Processes: find an executable as ``ros2 run`` does, start it with its log, stop it."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
import contextlib
from dataclasses import dataclass
import math
import os
from pathlib import Path
import signal
import subprocess
import time
from typing import Any

from ethd_device.errors import EthdError


def on_prefix_path(*parts: str) -> Iterator[Path]:
    """``<prefix>/<parts...>`` for every prefix on AMENT_PREFIX_PATH that has it as a file."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        path = Path(prefix, *parts)
        if prefix and path.is_file():
            yield path


def find_executable(pkg: str, exe: str) -> Path:
    """Find ``<prefix>/lib/<pkg>/<exe>`` on AMENT_PREFIX_PATH, the way ``ros2 run`` does."""
    for path in on_prefix_path('lib', pkg, exe):
        if os.access(path, os.X_OK):
            return path
    raise EthdError(f"no executable '{exe}' in package '{pkg}' on AMENT_PREFIX_PATH "
                    '(did you source scripts/env.sh or install/setup.bash?)')


@dataclass
class NodeProcess:
    """One started executable with its log file."""

    name: str
    proc: subprocess.Popen
    log: Path

    def stop(self, timeout: float = 15.0) -> int:
        """SIGINT, then wait (SIGKILL after ``timeout``); the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            return -9

    def tail(self, n: int = 5) -> str:
        """Last lines of its log."""
        try:
            return '\n'.join(self.log.read_text(errors='replace').splitlines()[-n:])
        except OSError:
            return ''


#: the environment variable of Fast DDS's XML profiles (Fast DDS 2.x, as in ROS 2 Jazzy)
DDS_PROFILE_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'


def dds_profile() -> Path | None:
    """The graph's Fast DDS profile (``share/ethd_bringup/config/fastdds_profile.xml``)."""
    return next(on_prefix_path('share', 'ethd_bringup', 'config', 'fastdds_profile.xml'), None)


def dds_profile_env(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """
    What a node's environment ``base`` (default: this process's) needs for the graph's profile.

    ``{}`` when ``base`` already names a profile. The profile shortens the DDS lease to 4 s,
    so that a node killed without leaving the graph is forgotten within 4 s instead of 20 (see
    the XML file).
    """
    profile = dds_profile()
    if profile is None or (os.environ if base is None else base).get(DDS_PROFILE_ENV):
        return {}
    return {DDS_PROFILE_ENV: str(profile)}


def start(pkg: str, exe: str, args: list[str], log_dir: Path,
          env: dict[str, str] | None = None) -> NodeProcess:
    """
    Start ``pkg exe`` (found as ``ros2 run`` finds it), output to ``log_dir/<exe>.log``.

    :param env: its environment (default: this process's), with the graph's Fast DDS profile
        added unless one is set (:func:`dds_profile_env`).
    """
    log_dir.mkdir(parents=True, exist_ok=True)
    log = log_dir / f'{exe}.log'
    base = os.environ if env is None else env
    with log.open('w') as f:
        proc = subprocess.Popen([str(find_executable(pkg, exe)), *args], stdout=f,
                                stderr=subprocess.STDOUT, env={**base, **dds_profile_env(base)})
    return NodeProcess(exe, proc, log)


@contextlib.contextmanager
def graph_watcher(name: str) -> Iterator[Any]:
    """A node of its own rclpy context that looks at the ROS graph, shut down after the block."""
    import rclpy
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node(name, context=ctx)
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def wait_for_nodes(names: set[str], timeout: float, namespace: str = '') -> set[str]:
    """
    Wait until the nodes ``names`` (without '/') are in the graph; the ones seen.

    :param namespace: the nodes' namespace ('' for the root, e.g. '/left').
    """
    ns = '/' + namespace.strip('/')
    seen: set[str] = set()
    with graph_watcher('ethd_up_watch') as node:
        end = time.monotonic() + timeout
        while time.monotonic() < end and seen != names:
            time.sleep(0.1)
            seen = names & {n for n, s in node.get_node_names_and_namespaces() if s == ns}
    return seen


def graph_occupants(namespace: str, node_names: list[str], topics: list[str],
                    wait: float = 2.5, poll: float = 0.1, settle: float = 0.3,
                    also: Callable[[], list[str]] | None = None) -> list[str]:
    """
    What already runs of a graph in ``namespace`` on this ROS domain: nodes and publishers.

    Watches the ROS graph for up to ``wait`` s, looking every ``poll`` s, for the nodes named
    ``node_names`` in the namespace and the topics among ``topics`` (relative, resolved in the
    namespace) that have a publisher. Once it has seen both a node and a publisher it keeps
    looking until ``settle`` s pass with nothing new (discovery names the graph's parts one by
    one: the first sighting may lack the sim), then returns. Discovery on the local host takes
    a few hundred ms, but over 1.2 s on a slow 2-core machine whose cores a running lockstep
    graph keeps busy (measured: a 0.7 s watch missed the graph there), so a free namespace
    costs the whole ``wait``.

    :param also: asked at every look: more that occupies the namespace (another run's claim,
        :mod:`ethd_bringup.graph_claim`), counted with the nodes.
    :return: e.g. ``['node /ethd_sim', 'publisher on /joint_states']``; empty: the namespace is
        free.
    """
    ns = '/' + namespace.strip('/')
    prefix = ns.rstrip('/') + '/'
    with graph_watcher('ethd_up_graph_check') as node:
        end = time.monotonic() + wait
        seen: list[str] = []
        quiet_since = math.inf
        while True:
            now = time.monotonic()
            nodes = [f'node {prefix}{n}' for n, s in sorted(node.get_node_names_and_namespaces())
                     if s == ns and n in node_names] + (also() if also is not None else [])
            pubs = [f'publisher on {prefix}{t}' for t in topics
                    if node.count_publishers(prefix + t) > 0]
            if nodes and pubs and nodes + pubs != seen:  # (the first sighting differs too)
                quiet_since = now
            if nodes or pubs:
                seen = nodes + pubs
            if now >= end or now - quiet_since >= settle:
                return seen
            time.sleep(poll)


def stop_all(procs: list[NodeProcess]) -> dict[str, int]:
    """
    SIGINT every process (last started first); their exit codes.

    SIGINT and SIGTERM are held off meanwhile (:func:`signals_held`): a second Ctrl-C, or a
    SIGTERM after it, must not abandon the processes not yet stopped.
    """
    with signals_held():
        return {p.name: p.stop() for p in reversed(procs)}


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Ignore SIGINT and SIGTERM for the block (in the main thread; elsewhere: nothing)."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield  # only the main thread gets signals (and may set their handlers)
        return
    old = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
