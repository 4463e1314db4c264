"""Start every node of the graph as its own process, show they are up, stop them (SIGINT)."""

from __future__ import annotations

import signal
import subprocess
import time

NODES = [
    ('ethd_sim', 'sim'), ('ethd_ring_driver', 'ring_driver'), ('ethd_estimator', 'estimator'),
    ('ethd_virtual_env', 'virtual_env'), ('ethd_controller', 'controller'),
]


def smoke(timeout: float = 20.0) -> int:
    """
    Start the five executables, wait until their fixed node names are in the graph, stop them.

    :return: 0 when every node came up and exited with code 0.
    """
    import rclpy

    from ethd_tools.cli import find_executable
    procs = [(pkg, subprocess.Popen([str(find_executable(pkg, exe))],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                    text=True)) for pkg, exe in NODES]
    rclpy.init()
    node = rclpy.create_node('ethd_smoke')
    wanted = {pkg for pkg, _ in NODES}
    seen: set[str] = set()
    end = time.monotonic() + timeout
    try:
        while time.monotonic() < end and seen != wanted:
            rclpy.spin_once(node, timeout_sec=0.1)
            seen = wanted & {n for n, ns in node.get_node_names_and_namespaces() if ns == '/'}
        time.sleep(1.0)  # let every node finish starting before it is stopped
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    for pkg in sorted(wanted):
        print(f"  /{pkg:18s} {'up' if pkg in seen else 'NOT FOUND'}")
    ok = seen == wanted
    for _pkg, p in procs:
        p.send_signal(signal.SIGINT)
    for pkg, p in procs:
        try:
            _, err = p.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()
            _, err = p.communicate()
        if p.returncode != 0:
            ok = False
            print(f'  /{pkg}: exit code {p.returncode}: {err.strip()[-300:]}')
    print('smoke: all nodes up and stopped cleanly' if ok else 'smoke: FAILED')
    return 0 if ok else 1
