"""
QoS of the ETHD streams (the generated topics reference lists every endpoint's).

- Control-path and sensor streams in **real time**: BEST_EFFORT, VOLATILE, KEEP_LAST, as ROS's
  sensor-data profile and most drivers' ``joint_states``. A late sample is worth nothing to a
  1 kHz loop (every consumer checks its inputs' ages), and a reliable writer pays for it on every
  sample: heartbeats, acknowledgements and a slower write. Measured on these 2-core machines
  (rclpy, Fast DDS, one 1 kHz raw JointState writer, two readers in other processes): a write
  takes 105 us reliable, 51 us best effort.
- The same streams in **lockstep**: RELIABLE, because the chain must never lose a step and the
  bag must hold every step (the graph waits, nothing is dropped).
- Depth 10 for the nodes' subscriptions in real time (a node that falls behind should not work
  through a backlog: it checks ages), 100 for every writer (a recorder a moment behind still gets
  every sample) and in lockstep (the chain waits, nothing may be overwritten).
- ``/tf``: RELIABLE, KEEP_LAST 100, what tf2's listeners (RViz) ask for.
- ``/clock``: RELIABLE, KEEP_LAST 10 (rclpy's time source subscribes best effort, which
  matches).
- ``/ethd/markers``: RELIABLE, KEEP_LAST 1 (RViz default).

A best-effort reader matches either kind of writer; a reliable reader does not match a
best-effort writer. Tools that listen to a real-time graph (``ethd view``, the recorder, a
user's ``ros2 topic echo``, which adapts to the writers) therefore read best effort.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

REALTIME_DEPTH = 10
LOCKSTEP_DEPTH = 100


def stream_qos(lockstep: bool = False, writer: bool = False) -> QoSProfile:
    """QoS of a data stream (``writer``: of its publisher)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST,
                      depth=LOCKSTEP_DEPTH if lockstep or writer else REALTIME_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE if lockstep
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def tf_qos() -> QoSProfile:
    """QoS of /tf (tf2's listeners: reliable, depth 100)."""
    return QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def clock_qos() -> QoSProfile:
    """QoS of /clock."""
    return QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def marker_qos() -> QoSProfile:
    """QoS of the RViz markers."""
    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
