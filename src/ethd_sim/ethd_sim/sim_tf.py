"""
The ``base`` -> ``ring`` transform on ``/tf`` (tf2_msgs/TFMessage): RViz can follow the ring.

The ring's position is the forward kinematics (``ethd_device.five_bar.fk``) of the encoder
angles the sim publishes on ``joint_states``: what a node on the real device would compute.
``/tf`` is absolute, by ROS convention; the frames are ``base`` and ``ring``, as the markers' and
the scans' (not prefixed with the namespace: for two graphs in one domain, remap ``/tf`` of
each, e.g. ``-r /tf:=/left/tf``). Sent over the raw-CDR path (``ethd_ros.wire``) with tf2's
QoS (reliable, depth 100), stamped like the joint states of the same step.
"""

from __future__ import annotations

from rclpy.node import Node

from ethd_device.five_bar import FiveBarGeometry, fk
from ethd_ros.qos import tf_qos
from ethd_ros.wire import M, WirePublisher, header, msg_class
from tf2_msgs.msg import TFMessage

TF_TOPIC = '/tf'
PARENT, CHILD = 'base', 'ring'


class RingTf:
    """Publishes base -> ring every ``every`` steps."""

    def __init__(self, node: Node, geometry: FiveBarGeometry, rate: float, dt: float,
                 lockstep: bool) -> None:
        """
        Create the publisher (none at rate 0).

        :param rate: Hz, at most the step rate (0: no transform published).
        :param dt: s, the step period.
        """
        self.geometry = geometry
        self.every = max(1, int(round(1.0 / (rate * dt)))) if rate > 0 else 0
        self.pub = (WirePublisher(node, TFMessage, TF_TOPIC, lockstep, tf_qos())
                    if self.every else None)
        self._cls = msg_class('tf2_msgs/msg/TFMessage')

    def maybe_publish(self, k: int, stamp_ns: int, q: tuple[float, float]) -> None:
        """Publish the transform of step ``k`` (encoder angles ``q``) if it is due."""
        if self.pub is None or k % self.every:
            return
        x, y = fk(self.geometry, q[0], q[1])
        tf = M.TransformStamped(
            header=header(stamp_ns, PARENT), child_frame_id=CHILD,
            transform=M.Transform(translation=M.Vector3(x=float(x), y=float(y), z=0.0),
                                  rotation=M.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)))
        self.pub.publish(self._cls(transforms=[tf]))
