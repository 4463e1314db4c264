"""
An rclpy node in a test process that records what the graph publishes, per topic.

Shared by the live graph tests (``test_graph_live.py``, ``test_realtime_live.py``).
"""

import contextlib
import threading
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from ethd_msgs.msg import ContactState, ControllerState, FingerState, FingerTruth, ProximityScan
from ethd_ros.node_main import make_executor

TOPICS = {'/ethd/proximity': (ProximityScan, 300.0), '/ethd/finger': (FingerState, 300.0),
          '/ethd/contact': (ContactState, 300.0),
          '/ethd/controller_state': (ControllerState, 1000.0),
          '/ethd/joint_torques': (JointState, 1000.0), '/joint_states': (JointState, 1000.0),
          '/ethd/finger_truth': (FingerTruth, 1000.0), '/clock': (Clock, 1000.0)}


def stamp(msg):
    s = msg.clock if isinstance(msg, Clock) else msg.header.stamp
    return s.sec + s.nanosec * 1e-9


class Observer:
    """A node in the test process recording (stamp, message) per topic."""

    def __init__(self, name, topics=tuple(TOPICS), reliable=False):
        """reliable: for a lockstep graph (its writers are reliable; nothing may be lost)."""
        self.node = rclpy.create_node(name)
        # the nodes' own executor: the default one falls behind a fast lockstep graph
        self.executor = make_executor()
        self.executor.add_node(self.node)
        self.got = {t: [] for t in topics}
        # best effort by default: matches any writer (the real-time streams' are best effort)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE if reliable
                         else ReliabilityPolicy.BEST_EFFORT)
        for topic in topics:
            cls = TOPICS[topic][0]
            self.node.create_subscription(cls, topic, self._cb(topic), qos)

    def _cb(self, topic):
        def cb(msg):
            self.got[topic].append((time.monotonic(), msg))
        return cb

    def spin(self, seconds, until=None, every=0.05):
        """Take messages for ``seconds`` or until ``until()`` holds, asked every ``every`` s.

        Not after every message: the predicates scan everything received so far, and asked a
        thousand times a second they took this process to most of a core, which a slow 2-core
        machine's real-time graph then lacked.
        """
        end = time.monotonic() + seconds
        check = time.monotonic() + every
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)
            if until is not None and time.monotonic() >= check:
                if until():
                    return True
                check = time.monotonic() + every
        return until is None or until()

    @contextlib.contextmanager
    def spinning(self):
        """Keep taking messages in a thread while the test blocks (e.g. waits for an exit)."""
        done = threading.Event()

        def loop():
            while not done.is_set():
                self.executor.spin_once(timeout_sec=0.01)
        th = threading.Thread(target=loop)
        th.start()
        try:
            yield
        finally:
            done.set()
            th.join()

    def states(self):
        return [m for _, m in self.got['/ethd/controller_state']]

    def close(self):
        """Destroy the node and shut its executor down.

        With rclpy's EventsExecutor, ``destroy_node`` alone leaves the subscriptions in the
        graph until the executor is shut down: this module's one rclpy context would then keep
        every earlier test's reliable readers (depth 1000, nobody reading) on the 1 kHz topics,
        and the later real-time graphs spend their CPU delivering to them.
        """
        if self.node is None:
            return
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()
        self.node = None
