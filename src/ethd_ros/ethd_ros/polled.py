"""
Subscriptions that no executor serves: the node takes the newest messages when it needs them.

A node that listens to a 1 kHz topic only to look a value up now and then (the estimator: the
ring pose at each 300 Hz scan; the ring driver's sim backend: the simulated finger at each scan;
the virtual environment: the forces of its 30 Hz markers) would otherwise wake up and run a
callback a thousand times a second; on a 2-core machine those wake-ups were a third of the
separate deployment's CPU. A :class:`PolledSubscription` is an ordinary DDS subscription of the
node (same name in the graph, same QoS matching, seen by ``ros2 node info``), but it is not
registered with the node's executor: the middleware keeps its last ``depth`` messages and the
node drains them with :meth:`PolledSubscription.take` (rclpy's own ``wait_for_message`` takes
messages the same way, with the subscription handle's ``take_message``). Messages arrive as raw
CDR bytes; :func:`cdr_stamp` reads a stamped message's header stamp without deserializing it.

The subscription's handle is released by :meth:`PolledSubscription.destroy` (the node's
``destroy_node`` does not know it).
"""

from __future__ import annotations

import struct
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile

from ethd_bag.typestore import typestore, warm
from ethd_ros.wire import type_name

_LE = struct.Struct('<iI')
_BE = struct.Struct('>iI')


def cdr_stamp(data: bytes) -> int | None:
    """
    The header stamp (ns) of a CDR message whose first field is a std_msgs/Header.

    :return: None when the data is too short or not CDR.
    """
    if len(data) < 12 or data[0] != 0:
        return None
    sec, nsec = (_LE if data[1] & 1 else _BE).unpack_from(data, 4)
    return sec * 1_000_000_000 + nsec


class PolledSubscription:
    """A subscription of ``node`` drained on demand (no callback, no executor wake-up)."""

    def __init__(self, node: Node, rcl_type: type, topic: str, qos: QoSProfile) -> None:
        """
        Subscribe ``topic`` (relative names resolve in the node's namespace, with remapping).

        :param qos: its history depth is how many messages wait to be taken.
        """
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        from rclpy.type_support import check_is_valid_msg_type
        check_is_valid_msg_type(rcl_type)  # imports the type support, as create_subscription
        self.node = node
        self.rcl_type = rcl_type
        self.name = type_name(rcl_type)
        warm(self.name)
        with node.handle:
            self.handle = _rclpy.Subscription(node.handle, rcl_type, topic,
                                              qos.get_c_qos_profile())
        self.topic_name = self.handle.get_topic_name()
        self._deserialize = typestore().deserialize_cdr

    def take(self) -> list[bytes]:
        """Every message waiting, oldest first, as raw CDR bytes."""
        out = []
        while True:
            got = self.handle.take_message(self.rcl_type, True)
            if got is None:
                return out
            out.append(got[0])

    def take_with_info(self) -> list[tuple[bytes, dict[str, Any]]]:
        """
        Every message waiting, oldest first, with its message info.

        :return: (raw CDR, info) pairs; the info's ``received_timestamp`` is when DDS received
            the message (ns, system clock), not when it was taken.
        """
        out = []
        while True:
            got = self.handle.take_message(self.rcl_type, True)
            if got is None:
                return out
            out.append((got[0], got[1]))

    def decode(self, data: bytes) -> Any:
        """A taken message as a rosbags object (raises on undecodable data)."""
        return self._deserialize(data, self.name)

    def get_publisher_count(self) -> int:
        """Matched publishers."""
        return self.handle.get_publisher_count()

    def destroy(self) -> None:
        """Release the subscription."""
        self.handle.destroy_when_not_in_use()
