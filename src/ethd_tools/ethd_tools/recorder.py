"""
The ETHD recorder (``ros2 run ethd_tools record``, ``ethd bag record``): topics -> rosbag2.

Subscribes (raw: the serialized bytes as received, no decode/re-encode; polled every
:data:`POLL_PERIOD` s, not a callback per message: each message keeps the time DDS received it)
to the chosen topics,
by default every ``ethd/*`` topic and ``joint_states`` of its own namespace (``/ethd/*`` and
``/joint_states`` in the root namespace; ``-r __ns:=/left``: ``/left/ethd/*``, ...) and the global
``/clock``, as they appear, and writes
them with :class:`SplitBagWriter` (mcap or sqlite3, optional splitting, ethd_msgs definitions
stored). SIGINT and SIGTERM stop it cleanly: it keeps taking what is in flight for a moment,
closes the bag and prints, per topic, the messages written and those it knows it missed (gaps
in the ``seq`` field of ethd_msgs messages), and how many carried a ``seq`` that does not
continue the topic's sequence (another publisher's, out of order: :class:`SeqTracker`).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import importlib
import os
import struct
import sys
import time
from typing import Any

from ethd_bag.bag_split import SplitBagWriter
from ethd_bag.schema import CLOCK, JOINT_STATES, NAMESPACE_KEY, TOPICS, resolve
from ethd_ros.polled import PolledSubscription

#: s between two takes of what came (a 1 kHz topic: 10 messages; the queues hold 1000)
POLL_PERIOD = 0.01
#: Recorded by default (relative names: in the recorder's namespace), and every ethd/* topic.
DEFAULT_TOPICS = (JOINT_STATES.name, CLOCK[0])
DEFAULT_PREFIX = 'ethd/'
#: Types whose CDR starts with a Header followed by ``uint32 seq``.
SEQ_TYPES = {t.msgtype for t in TOPICS if t.seq}
#: Types whose CDR starts with a builtin_interfaces/Time (Header.stamp or Clock.clock).
STAMPED_TYPES = {t.msgtype for t in TOPICS if t.frame is not None} | {CLOCK[1]}


def header_stamp(data: bytes) -> int:
    """Stamp (ns) of a CDR message that starts with a Time (after the 4-byte encapsulation)."""
    sec, nsec = struct.unpack_from('<iI', data, 4)
    return sec * 1_000_000_000 + nsec


def header_seq(data: bytes) -> int:
    """The ``uint32 seq`` right after a Header in a CDR message."""
    (n,) = struct.unpack_from('<I', data, 12)
    off = 16 + n
    off = 4 + ((off - 4 + 3) & ~3)
    (seq,) = struct.unpack_from('<I', data, off)
    return seq


class SeqTracker:
    """
    Messages missed on a topic, from the ``seq`` counters of the messages that came.

    The topic's sequence is the one its first message starts (``seq`` n first: n missed before
    it, if n is at most ``max_gap``). A message continues it when its ``seq`` is ahead of the
    last one by at most ``max_gap``; the ones skipped are missed. Any other ``seq`` (backwards,
    repeated, or far ahead: another publisher on the topic, a restarted one) is *foreign*:
    counted as such, and it changes nothing of the sequence, so it cannot make millions of
    messages look missed.
    """

    def __init__(self, max_gap: int = 100_000) -> None:
        """:param max_gap: the largest jump still taken as lost messages (100 s at 1 kHz)."""
        self.max_gap = max_gap
        self.last: int | None = None
        self.missed = 0
        self.foreign = 0

    def add(self, seq: int) -> None:
        """Count one message's ``seq``."""
        if self.last is None:  # seq counts from 0: a first seq n means n were missed before it
            self.missed += seq if seq <= self.max_gap else 0
            self.last = seq
        elif self.last < seq <= self.last + 1 + self.max_gap:
            self.missed += seq - self.last - 1
            self.last = seq
        else:
            self.foreign += 1


@dataclass
class TopicStats:
    """Per-topic counters."""

    msgtype: str
    written: int = 0
    seq: SeqTracker = field(default_factory=SeqTracker)

    @property
    def missed(self) -> int:
        """Messages known missed (gaps in ``seq``)."""
        return self.seq.missed


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Command line of the recorder."""
    ap = argparse.ArgumentParser(prog='record', description=__doc__.splitlines()[1])
    ap.add_argument('-o', '--output', required=True, help='bag directory to create')
    ap.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    ap.add_argument('--topics', nargs='+', metavar='TOPIC',
                    help="topics to record, relative names in the recorder's namespace "
                         '(default: ethd/*, joint_states, /clock)')
    ap.add_argument('--max-duration', type=float, default=0.0, metavar='S',
                    help='split: seconds of messages per file (0: no split)')
    ap.add_argument('--max-size', type=int, default=0, metavar='BYTES',
                    help='split: bytes per file (0: no split)')
    ap.add_argument('--stamps', choices=('receive', 'header'), default='receive',
                    help='bag time of a message: the time DDS received it (like ros2 bag) or '
                         'its header stamp (lockstep runs: sim time; a type without a header '
                         'gets the newest header stamp seen)')
    ap.add_argument('--reliability', choices=('best_effort', 'reliable'), default='best_effort',
                    help='QoS of the subscriptions. best_effort (default) matches every writer, '
                         'reliable ones included (the real-time streams are best effort); '
                         'reliable: retransmitted losses, but only reliable writers match '
                         '(lockstep runs: every step in the bag)')
    ap.add_argument('--scenario', metavar='YAML',
                    help="store this scenario file in the bag's custom data (ethd.scenario)")
    ap.add_argument('--wait-topics', nargs='+', default=[], metavar='TOPIC',
                    help="announce 'ethd_recorder' on /ethd_graph/ready (latched) once each of "
                         'these topics has a matched publisher (the sim can wait for it)')
    ap.add_argument('--executor', choices=('single', 'events'), default='single',
                    help="single (default): receive stamps are DDS's own (rclpy's MessageInfo); "
                         'events: about half the CPU per message, but receive stamps are taken '
                         "when the callback runs (the recorder's own lag enters them): for 1 kHz "
                         'real-time runs on few cores')
    ap.add_argument('--nice', type=int, default=0, metavar='N',
                    help="lower the recorder's priority by N (0-19): the control loop first")
    ap.add_argument('--drain', type=float, default=0.5, metavar='S',
                    help='after a stop signal, keep taking in-flight messages this long')
    return ap.parse_args(argv)


class Recorder:
    """Subscriptions -> SplitBagWriter."""

    def __init__(self, node: Any, args: argparse.Namespace) -> None:
        """Open the bag and subscribe to the topics known so far."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        from ethd_bag.typestore import typestore
        ns = node.get_namespace().rstrip('/')
        custom = {NAMESPACE_KEY: ns or '/'}
        if args.scenario:
            with open(args.scenario) as f:
                custom['ethd.scenario'] = f.read()
        self.node = node
        self.args = args
        self.ns = ns
        self.prefix = resolve(DEFAULT_PREFIX, ns)
        self.defaults = {resolve(t, ns) for t in DEFAULT_TOPICS}
        self.wait_topics = [resolve(t, ns) for t in args.wait_topics]
        self.bag = SplitBagWriter(args.output, typestore(), args.storage, args.max_duration,
                                  args.max_size, custom)
        self.qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE
                              if args.reliability == 'reliable' else ReliabilityPolicy.BEST_EFFORT)
        self.stats: dict[str, TopicStats] = {}
        self.explicit = [resolve(t, ns) for t in args.topics or []]
        self.last_msg_wall = time.monotonic()
        self._subs: dict[str, PolledSubscription] = {}
        self._handlers: dict[str, Any] = {}
        self._ready_pub = None
        self.last_header_ns = 0
        # the project's own topics can be subscribed before anyone publishes them
        known = {resolve(t.name, ns): t.msgtype for t in TOPICS}
        known[CLOCK[0]] = CLOCK[1]
        for topic, msgtype in known.items():
            if self._wanted(topic):
                self._subscribe(topic, msgtype)
        self.discover()

    def _wanted(self, topic: str) -> bool:
        if self.explicit:
            return topic in self.explicit
        return topic.startswith(self.prefix) or topic in self.defaults

    def discover(self) -> None:
        """Subscribe to wanted topics that have appeared in the graph."""
        for topic, types in self.node.get_topic_names_and_types():
            if topic not in self.stats and self._wanted(topic) and types:
                self._subscribe(topic, types[0])

    def _subscribe(self, topic: str, msgtype: str) -> None:
        pkg, _, name = msgtype.split('/')
        try:
            cls = getattr(importlib.import_module(f'{pkg}.msg'), name)
        except (ImportError, AttributeError):
            self.node.get_logger().warning(f'{topic}: type {msgtype} not importable, skipped')
            self.stats[topic] = TopicStats(msgtype)
            return
        try:
            self.bag.add_topic(topic, msgtype)
        except Exception as exc:  # rosbags lacks the definition of an outside type
            self.node.get_logger().warning(f'{topic}: cannot record {msgtype} ({exc})')
            self.stats[topic] = TopicStats(msgtype)
            return
        st = self.stats[topic] = TopicStats(msgtype)
        header_mode = self.args.stamps == 'header'
        by_header = header_mode and msgtype in STAMPED_TYPES
        has_seq = msgtype in SEQ_TYPES
        clock = self.node.get_clock()

        def on_msg(data: bytes, info: dict[str, Any] | None = None) -> None:
            if by_header:
                stamp = self.last_header_ns = header_stamp(data)
            elif header_mode:  # a type without a leading header: the newest header time seen
                stamp = self.last_header_ns
            else:  # when DDS received it (not when this callback ran): no callback lag
                stamp = (info or {}).get('received_timestamp') or clock.now().nanoseconds
            self.bag.write(topic, stamp, data)
            st.written += 1
            if has_seq:
                st.seq.add(header_seq(data))
            self.last_msg_wall = time.monotonic()

        self._subs[topic] = PolledSubscription(self.node, cls, topic, self.qos)
        self._handlers[topic] = on_msg

    def poll(self) -> int:
        """Write everything that came since the last poll, in reception order; how many."""
        got = [(info.get('received_timestamp') or 0, topic, data, info)
               for topic, sub in self._subs.items() for data, info in sub.take_with_info()]
        got.sort(key=lambda m: m[0])
        for _, topic, data, info in got:
            self._handlers[topic](data, info)
        return len(got)

    def check_ready(self) -> None:
        """Announce readiness once every ``--wait-topics`` topic has a matched publisher."""
        if not self.wait_topics or self._ready_pub is not None:
            return
        if all(t in self._subs and self._subs[t].get_publisher_count() > 0
               for t in self.wait_topics):
            from std_msgs.msg import String

            from ethd_ros.ready import READY_TOPIC, ready_qos
            self._ready_pub = self.node.create_publisher(String, READY_TOPIC, ready_qos())
            announce = String(data=self.node.get_name())
            self._ready_pub.publish(announce)
            self.node.create_timer(0.5, lambda: self._ready_pub.publish(announce))
            self.node.get_logger().info(f'all {len(self.wait_topics)} topics matched')

    def close(self) -> None:
        """Close the bag; print the summary; release the subscriptions."""
        self.bag.close()
        for sub in self._subs.values():
            sub.destroy()
        self._subs.clear()
        print(f'recorded {self.bag.path}:')
        for topic in sorted(self.stats):
            s = self.stats[topic]
            odd = f'  {s.seq.foreign} out of sequence' if s.seq.foreign else ''
            print(f'  {topic:28s} {s.written:8d} written  {s.missed:6d} missed  ({s.msgtype})'
                  f'{odd}')
        sys.stdout.flush()


def main(argv: list[str] | None = None) -> int:
    """
    Run the recorder until SIGINT/SIGTERM; 0, or 2 for a bad start, 1 for a failed write.

    Every way out (a stop signal, an error at start-up, the bag's write failing: a full or
    read-only disk, a file size limit, any other exception) closes what it can of the bag,
    removes the node from the executor, shuts the executor down, destroys the node and shuts
    rclpy down: the node leaves the ROS graph at once instead of staying in other
    participants' view until its DDS lease runs out.
    """
    import rclpy
    from rclpy.utilities import remove_ros_args

    from ethd_ros.node_main import init_with_stop_flag

    raw = sys.argv if argv is None else ['record', *argv]
    args = parse_args(remove_ros_args(raw)[1:])
    stop = init_with_stop_flag(raw)
    node = ex = rec = None
    try:
        node = rclpy.create_node('ethd_recorder')
        try:
            rec = Recorder(node, args)
        except (FileExistsError, OSError, ValueError) as exc:
            print(f'record: error: {exc}', file=sys.stderr)
            return 2
        ex = _executor(args.executor)
        ex.add_node(node)
        _record(node, rec, ex, args, stop)
        closing, rec = rec, None
        closing.close()
        return 0
    except OSError as exc:  # the bag's write failed: what is finished stays readable
        print(f'record: error: writing {args.output} failed ({exc}); the bag keeps every '
              'finished file', file=sys.stderr)
        return 1
    finally:
        _release(node, rec, ex)


def _executor(kind: str) -> Any:
    """The recorder's executor: 'single' or 'events' (:func:`ethd_ros.node_main.make_executor`)."""
    if kind == 'single':
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()
    from ethd_ros.node_main import make_executor
    os.environ['ETHD_EXECUTOR'] = 'events'
    return make_executor()


def _record(node: Any, rec: Recorder, ex: Any, args: argparse.Namespace,
            stop: dict[str, int | None]) -> None:
    """Record until a stop signal, then take what is in flight for ``--drain`` s."""
    if args.nice:
        try:
            os.nice(args.nice)
        except OSError as exc:
            node.get_logger().warning(f'--nice {args.nice} refused ({exc})')
    failed: list[OSError] = []

    def poll() -> None:
        # a write that fails ends the recording: raised from the callback, the executor would
        # log it as FATAL with a traceback, and go on calling it
        try:
            rec.poll()
        except OSError as exc:
            failed.append(exc)

    node.create_timer(0.5, rec.discover)
    node.create_timer(0.05, rec.check_ready)
    node.create_timer(POLL_PERIOD, poll)
    node.get_logger().info(f'recording to {args.output}')
    while stop['signal'] is None and not failed:
        ex.spin_once(timeout_sec=0.1)
    if failed:
        raise failed[0]
    end = time.monotonic() + max(args.drain, 0.0)
    rec.last_msg_wall = time.monotonic()
    while time.monotonic() < end and time.monotonic() - rec.last_msg_wall < 0.2:
        if not rec.poll():
            time.sleep(0.01)
    rec.poll()


def _release(node: Any, rec: Recorder | None, ex: Any) -> None:
    """
    Close the bag if still open (an error), then the executor, the node and rclpy.

    The EventsExecutor keeps a node's entities in the graph until it is shut down, whether or
    not the node is destroyed.
    """
    import rclpy
    if rec is not None:
        try:
            rec.close()
        except Exception as exc:  # the write that failed may fail again at the close
            print(f'record: closing {rec.bag.path} failed too ({exc})', file=sys.stderr)
    if ex is not None:
        if node is not None:
            ex.remove_node(node)
        ex.shutdown()
    if node is not None:
        node.destroy_node()
    rclpy.try_shutdown()


def entry() -> None:
    """Console-script entry point."""
    sys.exit(main())
