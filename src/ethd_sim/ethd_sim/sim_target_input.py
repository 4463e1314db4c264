"""
The sim's live finger target: ``ethd/operator_target`` and RViz's ``/clicked_point``.

Both are ``geometry_msgs/PointStamped`` in the base frame (x, y in m; z ignored). The relative
``ethd/operator_target`` is the graph's (``/ethd/operator_target`` in the root namespace,
``/left/ethd/operator_target`` in ``/left``; ``ethd teleop`` publishes it); ``/clicked_point``
is absolute because RViz's "Publish Point" tool publishes there, in RViz's fixed frame: only
``base`` (or an empty frame) is accepted, so set RViz's fixed frame to ``base``. A point in
another frame, NaN/inf or outside the workspace is refused with a warning and changes nothing.
Every ``/clicked_point`` is logged, accepted or refused (``ros2 topic pub --once`` may leave
before discovery matches and lose its point: use ``-w 1`` or ``--keep-alive 1``).
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import PointStamped
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from ethd_ros.throttle import Throttled
from ethd_sim.finger_target import TargetFollower

#: Relative topic of the operator's target (``ethd teleop``).
OPERATOR_TARGET = 'ethd/operator_target'
#: RViz's "Publish Point" topic.
CLICKED_POINT = '/clicked_point'
#: Frames a target may be given in.
FRAMES = ('', 'base')


class TargetInput:
    """Subscriptions that hand accepted targets to a :class:`TargetFollower`."""

    def __init__(self, node: Node, follower: TargetFollower) -> None:
        """Subscribe both topics on ``node``."""
        self.node = node
        self.follower = follower
        self.accepted = 0
        self.refused = 0
        self._warn = Throttled(node.get_logger().warning, 1.0)
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.subs = [node.create_subscription(PointStamped, topic,
                                              lambda m, t=topic: self._on_point(t, m), qos)
                     for topic in (OPERATOR_TARGET, CLICKED_POINT)]

    def _on_point(self, topic: str, msg: Any) -> None:
        frame = msg.header.frame_id
        if frame not in FRAMES:
            reason = (f"frame '{frame}' is not the base frame (set RViz's fixed frame to "
                      "'base')")
        else:
            reason = self.follower.set_goal(msg.point.x, msg.point.y)
        # a point published by hand (RViz, ros2 topic pub) is logged every time; the teleop's
        # stream, dozens a second, at most twice a second
        clicked = topic == CLICKED_POINT
        log = self.node.get_logger()
        if reason:
            self.refused += 1
            if clicked:
                log.warning(f'{topic}: target refused: {reason}')
            else:
                self._warn(f'{topic}: target refused: {reason}')
            return
        self.accepted += 1
        text = f'{topic}: finger target ({msg.point.x:.4f}, {msg.point.y:.4f}) m accepted'
        if clicked:
            log.info(text)
        else:
            log.info(text, throttle_duration_sec=0.5)
