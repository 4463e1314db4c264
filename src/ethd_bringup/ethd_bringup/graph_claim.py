"""
A claim on a namespace: a node that says "a graph starts or runs here" before it does.

Looking at the graph for the nodes and topics of a running graph is not enough: two runs
started a second apart both look while neither has started anything, and both go on (their
inputs then mix and the controller refuses every tick). So ``ethd up`` first puts a claim
node into the namespace (``ethd_claim_<start time>_<pid>``, a node of its own rclpy context,
held until the run ends), then looks: an older claim in the namespace is another run that was
first, and this one refuses. Once its graph runs, :meth:`GraphClaim.mixed` counts the
publishers of the graph's topics: more than one on any is another source (a run that claimed
nothing, a bag player), and the run stops.
"""

from __future__ import annotations

from collections.abc import Iterable
import os
import re
import time
from typing import Any

#: the claim nodes' names start with this
CLAIM_PREFIX = 'ethd_claim_'
_CLAIM = re.compile(rf'^{CLAIM_PREFIX}([0-9a-f]+)_(\d+)$')


def claim_name(t_ns: int, pid: int) -> str:
    """The claim node's name for a run claimed at ``t_ns`` (ns since the epoch) by ``pid``."""
    return f'{CLAIM_PREFIX}{t_ns:x}_{pid}'


def parse_claim(name: str) -> tuple[int, int] | None:
    """(claim time ns, pid) of a claim node's name; None for any other name."""
    m = _CLAIM.match(name)
    return (int(m.group(1), 16), int(m.group(2))) if m else None


def older_claims(mine: str, names: Iterable[str]) -> list[str]:
    """
    The claims among ``names`` made before ``mine`` (claim time, then pid, breaks ties).

    Each as ``claim of pid N, M.M s old``.
    """
    me = parse_claim(mine)
    out = []
    for name in sorted(set(names)):
        other = parse_claim(name)
        if other is not None and me is not None and other < me:
            age = max(0.0, (time.time_ns() - other[0]) / 1e9)
            out.append(f'claim of pid {other[1]}, {age:.1f} s old')
    return out


class GraphClaim:
    """The claim node of a run in ``namespace``; :meth:`release` (or ``with``) ends it."""

    def __init__(self, namespace: str = '') -> None:
        import rclpy
        self.namespace = '/' + namespace.strip('/')
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.name = claim_name(time.time_ns(), os.getpid())
        self.node: Any = rclpy.create_node(self.name, namespace=self.namespace,
                                           context=self.context)

    def __enter__(self) -> GraphClaim:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.release()

    def older(self) -> list[str]:
        """The claims of runs in the namespace that claimed it before this one."""
        return older_claims(self.name, [n for n, s in self.node.get_node_names_and_namespaces()
                                        if s == self.namespace])

    def mixed(self, topics: Iterable[str]) -> list[str]:
        """
        The graph's topics (relative) that have more than one publisher: ``'/t (2)'`` each.

        While this run's graph runs, one publisher per topic is its own.
        """
        prefix = self.namespace.rstrip('/') + '/'
        counts = [(prefix + t, self.node.count_publishers(prefix + t)) for t in topics]
        return [f'{t} ({n})' for t, n in counts if n > 1]

    def release(self) -> None:
        """Leave the graph: the namespace is free for the next run."""
        import rclpy
        if self.node is not None:
            self.node.destroy_node()
            self.node = None
            rclpy.try_shutdown(context=self.context)
