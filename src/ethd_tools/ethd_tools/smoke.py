"""Start every node of the graph as its own process, show they are up, stop them (SIGINT)."""

from __future__ import annotations

from pathlib import Path
import tempfile
import time

from ethd_bringup.nodes import GRAPH, SIM

NODES = [SIM, *GRAPH]


def smoke(timeout: float = 20.0) -> int:
    """
    Start the five executables, wait until their fixed node names are in the graph, stop them.

    :return: 0 when every node came up and exited with code 0.
    """
    from ethd_bringup.process import start, stop_all, wait_for_nodes
    logs = Path(tempfile.mkdtemp(prefix='ethd_smoke_'))
    procs: list = []
    wanted = {pkg for pkg, _ in NODES}
    try:  # a signal while they start stops the ones started
        for pkg, exe in NODES:
            procs.append(start(pkg, exe, [], logs))
        seen = wait_for_nodes(wanted, timeout)
        time.sleep(1.0)  # let every node finish starting before it is stopped
    finally:
        codes = stop_all(procs)
    for pkg in sorted(wanted):
        print(f"  /{pkg:18s} {'up' if pkg in seen else 'NOT FOUND'}")
    ok = seen == wanted
    for p in procs:
        if codes[p.name] != 0:
            ok = False
            print(f'  {p.name}: exit code {codes[p.name]}: {p.tail(3)}')
    print('smoke: all nodes up and stopped cleanly' if ok else f'smoke: FAILED (logs: {logs})')
    return 0 if ok else 1
