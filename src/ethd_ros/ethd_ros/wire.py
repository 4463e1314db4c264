"""
The hot path's messages on the wire: raw CDR, (de)serialized by rosbags instead of rclpy.

rclpy turns every received message into a Python object through its C type support: 24 us for
a ``JointState``, 39 us for a ``FingerState``, 54 us for a ``ControllerState`` on the project's
2-core machines, about a third of the graph's CPU at 1 kHz. rosbags' generated CDR code does
the same in 7-16 us. The nodes therefore subscribe with ``raw=True`` and publish serialized
bytes; the messages they handle are rosbags' dataclasses, with the same field names as the
rclpy classes (float64 arrays are numpy arrays). On the wire nothing changes: same types, same
CDR, any ROS 2 tool reads them.

Nodes composed in one process (:func:`enable_local_bus`, as rclcpp's intra-process
communication does for C++ components) also hand each message object straight to the
subscribers of the same process: no deserialization and no executor round trip, so the
estimator -> virtual env -> controller chain runs in one callback. Every message still goes out
over DDS for the other processes (sim, recorder, tools); a subscription whose topic has a
publisher in the process is served locally only, and the nodes of the process that subscribe
to the same outside topic share one DDS subscription (one deserialization per message).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

from ethd_bag.typestore import typestore, warm
from ethd_ros.qos import stream_qos
from ethd_ros.throttle import Throttled


def type_name(rcl_type: type) -> str:
    """'pkg/msg/Name' of an rclpy message class."""
    return f"{rcl_type.__module__.split('.')[0]}/msg/{rcl_type.__name__}"


@cache
def msg_class(name: str) -> Any:
    """The rosbags class of message type ``name`` ('pkg/msg/Name')."""
    return typestore().types[name]


class Msgs:
    """The rosbags classes of the graph's messages, by short name (``Msgs.JointState``)."""

    def __getattr__(self, short: str) -> Any:
        """Look the class up among the types the nodes use."""
        for pkg in ('sensor_msgs', 'ethd_msgs', 'std_msgs', 'geometry_msgs',
                    'builtin_interfaces', 'rosgraph_msgs', 'visualization_msgs'):
            full = f'{pkg}/msg/{short}'
            if full in typestore().types:
                cls = msg_class(full)
                setattr(self, short, cls)
                return cls
        raise AttributeError(short)


#: ``M.JointState(...)``, ``M.Header(...)``: rosbags message classes.
M = Msgs()


def stamp(ns: int) -> Any:
    """A builtin_interfaces/Time (rosbags) from integer nanoseconds."""
    return M.Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def header(ns: int, frame: str) -> Any:
    """A std_msgs/Header (rosbags)."""
    return M.Header(stamp=stamp(ns), frame_id=frame)


def point(x: float, y: float) -> Any:
    """A geometry_msgs/Point (rosbags) in the device plane."""
    return M.Point(x=float(x), y=float(y), z=0.0)


def vec(x: float, y: float) -> Any:
    """A geometry_msgs/Vector3 (rosbags) in the device plane."""
    return M.Vector3(x=float(x), y=float(y), z=0.0)


class LocalBus:
    """Topics published in this process and their in-process subscribers."""

    def __init__(self) -> None:
        """An empty bus."""
        self.published: set[str] = set()
        self.subscribers: dict[str, list[Callable[[Any], None]]] = {}
        #: outside topics: the node holding the shared subscription, and the subscription
        self.relayed: dict[str, tuple[Node, Subscription]] = {}


_BUS: LocalBus | None = None


def enable_local_bus() -> LocalBus:
    """Serve subscriptions from publishers of this process directly (composed nodes)."""
    global _BUS
    _BUS = LocalBus()
    return _BUS


class LocalSubscription:
    """A subscription served by a publisher of the same process."""

    def __init__(self, topic: str) -> None:
        """:param topic: the resolved topic name."""
        self.topic_name = topic

    def get_publisher_count(self) -> int:
        """The local publisher."""
        return 1


class WirePublisher:
    """A publisher of rosbags messages, sent as CDR bytes."""

    def __init__(self, node: Node, rcl_type: type, topic: str, lockstep: bool,
                 qos: QoSProfile | None = None) -> None:
        """
        Create the rclpy publisher of ``rcl_type`` on ``topic``.

        :param qos: default: a data stream's writer QoS in this timing (``stream_qos``).
        """
        self.pub = node.create_publisher(rcl_type, topic,
                                         qos or stream_qos(lockstep, writer=True))
        self.name = type_name(rcl_type)
        warm(self.name)
        self._serialize = typestore().serialize_cdr
        self._local: list[Callable[[Any], None]] = []
        if _BUS is not None:
            topic = self.pub.topic_name
            _BUS.published.add(topic)
            self._local = _BUS.subscribers.setdefault(topic, [])
            relay = _BUS.relayed.pop(topic, None)
            if relay is not None:  # subscribed before this publisher existed: now local only
                relay[0].destroy_subscription(relay[1])

    def publish(self, msg: Any) -> None:
        """
        Hand ``msg`` (a rosbags message of this type) to the in-process subscribers, then send it.

        In-process first: the chain the message triggers (estimate -> contact -> torque) runs
        before this DDS write, so the torque, the only output another process waits for, leaves
        first and the recorder's copies follow.
        """
        for callback in self._local:
            callback(msg)
        self.pub.publish(bytes(self._serialize(msg, self.name)))

    def get_subscription_count(self) -> int:
        """Matched subscriptions."""
        return self.pub.get_subscription_count()


def subscribe(node: Node, rcl_type: type, topic: str, callback: Callable[[Any], None],
              qos: QoSProfile, local: bool = True) -> Subscription | LocalSubscription:
    """
    Subscribe raw; ``callback`` gets rosbags messages (undecodable data is dropped).

    With the local bus on and a publisher of ``topic`` in this process, the subscription is
    served by it directly.

    :param local: False: always over DDS (an input that closes a loop, like the sim's torque,
        which would otherwise recurse through the whole chain in lockstep).
    """
    if _BUS is not None and local:
        resolved = node.resolve_topic_name(topic)
        callbacks = _BUS.subscribers.setdefault(resolved, [])
        if resolved in _BUS.published:
            callbacks.append(callback)
            return LocalSubscription(resolved)
        if resolved in _BUS.relayed:
            callbacks.append(callback)
            return _BUS.relayed[resolved][1]
        callbacks.append(callback)

        def fan_out(msg: Any) -> None:
            for cb in callbacks:
                cb(msg)
        sub = _subscribe_raw(node, rcl_type, topic, fan_out, qos)
        _BUS.relayed[resolved] = (node, sub)
        return sub
    return _subscribe_raw(node, rcl_type, topic, callback, qos)


def _subscribe_raw(node: Node, rcl_type: type, topic: str, callback: Callable[[Any], None],
                   qos: QoSProfile) -> Subscription:
    name = type_name(rcl_type)
    warm(name)
    deserialize = typestore().deserialize_cdr
    warn = Throttled(node.get_logger().warning, 1.0)

    def on_raw(data: bytes) -> None:
        try:
            msg = deserialize(data, name)
        except Exception:  # noqa: BLE001 - rosbags raises several types for bad CDR
            warn(f'{topic}: undecodable {name} message dropped')
            return
        callback(msg)

    return node.create_subscription(rcl_type, topic, on_raw, qos, raw=True)
