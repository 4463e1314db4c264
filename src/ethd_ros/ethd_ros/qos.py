"""
QoS of the ETHD streams (documented in the README's topic table).

- Control-path and sensor streams: RELIABLE, VOLATILE, KEEP_LAST. Reliable so that lockstep
  never loses a step and a recorder sees every sample; volatile because a late joiner has no use
  for old samples. Depth 10 for the nodes' subscriptions in real time (a node that falls behind
  should not work through a backlog: it checks ages), 100 for every writer (a recorder a moment
  behind still gets every sample) and in lockstep (the chain waits, nothing may be
  overwritten).
- ``/clock``: RELIABLE, KEEP_LAST 10 (rclpy's time source subscribes best effort, which
  matches).
- ``/ethd/markers``: RELIABLE, KEEP_LAST 1 (RViz default).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

REALTIME_DEPTH = 10
LOCKSTEP_DEPTH = 100


def stream_qos(lockstep: bool = False, writer: bool = False) -> QoSProfile:
    """QoS of a data stream (``writer``: of its publisher)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST,
                      depth=LOCKSTEP_DEPTH if lockstep or writer else REALTIME_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def clock_qos() -> QoSProfile:
    """QoS of /clock."""
    return QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def marker_qos() -> QoSProfile:
    """QoS of the RViz markers."""
    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
