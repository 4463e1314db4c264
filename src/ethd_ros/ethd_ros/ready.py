"""
Graph readiness for a lossless lockstep start.

A lockstep run must not begin before every node's subscriptions are matched with their
publishers, or step 0's messages are lost and the run differs from the headless one. Each node
announces its name on :data:`READY_TOPIC` once all its input subscriptions have a matched
publisher, and repeats it every 0.5 s (latching alone proved unreliable for late joiners across
several writers); the sim (parameter ``wait_for_nodes``) and tools wait for the names.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

#: Relative: a namespaced graph announces on ``/NS/ethd_graph/ready``.
READY_TOPIC = 'ethd_graph/ready'


def ready_qos() -> QoSProfile:
    """Latched: a late subscriber gets each node's announcement."""
    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


class ReadyAnnouncer:
    """Publish this node's name on READY_TOPIC once ``subscriptions`` all have publishers."""

    def __init__(self, node: Node, subscriptions: Callable[[], Sequence[Any]]) -> None:
        """:param subscriptions: returns the subscriptions to check (may grow over time)."""
        self.node = node
        self._subs = subscriptions
        self._pub = node.create_publisher(String, READY_TOPIC, ready_qos())
        self.ready = False
        self._timer = node.create_timer(0.05, self._check)

    def _check(self) -> None:
        subs = self._subs()
        if all(s.get_publisher_count() > 0 for s in subs):
            self._pub.publish(String(data=self.node.get_name()))
            self.ready = True
            self._timer.cancel()
            self._timer = self.node.create_timer(0.5, self._repeat)
            self.node.get_logger().info(f'inputs matched ({len(subs)} subscriptions): ready')

    def _repeat(self) -> None:
        self._pub.publish(String(data=self.node.get_name()))


class ReadyWatcher:
    """Collect the names announced on READY_TOPIC."""

    def __init__(self, node: Node, wanted: Sequence[str]) -> None:
        """:param wanted: node names to wait for (empty: ready at once)."""
        self.wanted = {w for w in wanted if w}
        self.seen: set[str] = set()
        if self.wanted:
            node.create_subscription(String, READY_TOPIC, self._on, ready_qos())

    def _on(self, msg: String) -> None:
        self.seen.add(msg.data)

    @property
    def ready(self) -> bool:
        """True once every wanted node has announced itself."""
        return self.wanted <= self.seen

    def missing(self) -> list[str]:
        """The names not announced yet."""
        return sorted(self.wanted - self.seen)
