"""
The ETHD player (``ros2 run ethd_tools play``, ``ethd bag play``): a bag back onto its topics.

Republishes the serialized messages exactly as recorded, with the recorded timing (bag time
stamps) scaled by ``--rate``, from ``--start-offset`` seconds into the bag, optionally in a
loop, optionally publishing ``/clock`` with the bag time so that nodes with
``use_sim_time:=true`` follow it. ``--topics`` selects, ``--remap FROM:=TO`` renames. The bag is
read and checked completely before the first message goes out, so a truncated or corrupted bag
gives a one-line error and publishes nothing.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from typing import Any

from ethd_bag.bag_read import load_messages
from ethd_bag.errors import BagError


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Command line of the player."""
    ap = argparse.ArgumentParser(prog='play', description=__doc__.splitlines()[1])
    ap.add_argument('bag')
    ap.add_argument('--rate', type=float, default=1.0, help='time factor (2: twice as fast)')
    ap.add_argument('--start-offset', type=float, default=0.0, metavar='S',
                    help='start this many seconds into the bag')
    ap.add_argument('--loop', action='store_true', help='play again and again')
    ap.add_argument('--clock', type=float, nargs='?', const=1000.0, default=0.0, metavar='HZ',
                    help='publish /clock with the bag time at HZ (default 1000 when given)')
    ap.add_argument('--topics', nargs='+', metavar='TOPIC', help='only these topics')
    ap.add_argument('--remap', nargs='+', default=[], metavar='FROM:=TO', help='rename topics')
    ap.add_argument('--delay', type=float, default=1.0, metavar='S',
                    help='wait this long after creating the publishers (discovery)')
    ap.add_argument('--wait-for-subscribers', type=float, default=0.0, metavar='S',
                    help='then wait up to S seconds until every topic has a subscriber')
    args = ap.parse_args(argv)
    if not args.rate > 0:
        ap.error('--rate must be > 0')
    if args.start_offset < 0:
        ap.error('--start-offset must be >= 0')
    return args


def _remaps(items: list[str]) -> dict[str, str]:
    out = {}
    for item in items:
        if ':=' not in item:
            raise BagError(f'--remap {item!r}: expected FROM:=TO')
        a, b = item.split(':=', 1)
        out[a] = b
    return out


def play(node: Any, args: argparse.Namespace, stop: dict[str, Any]
         ) -> tuple[dict[str, int], list[float]]:
    """Publish the bag; the messages published per (output) topic, and each one's lateness (s)."""
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from ethd_ros.stamps import from_ns
    remap = _remaps(args.remap)
    msgs, types = load_messages(args.bag, args.topics)
    if not msgs:
        raise BagError(f'{args.bag}: no messages to play' +
                       (f" on {', '.join(args.topics)}" if args.topics else ''))
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {}
    for topic, msgtype in types.items():
        pkg, _, name = msgtype.split('/')
        try:
            cls = getattr(importlib.import_module(f'{pkg}.msg'), name)
        except (ImportError, AttributeError):
            raise BagError(f'{topic}: message type {msgtype} is not installed') from None
        pubs[topic] = node.create_publisher(cls, remap.get(topic, topic), qos)
    clock_pub = node.create_publisher(Clock, '/clock', qos) if args.clock > 0 else None
    t_first = msgs[0][1]
    start = t_first + int(args.start_offset * 1e9)
    msgs = [m for m in msgs if m[1] >= start]
    counts = {remap.get(t, t): 0 for t in types}
    time.sleep(max(args.delay, 0.0))
    end = time.monotonic() + args.wait_for_subscribers
    while any(p.get_subscription_count() < 1 for p in pubs.values()):
        if time.monotonic() > end or stop['signal'] is not None:
            break
        time.sleep(0.05)
    clock_period = int(1e9 / args.clock) if clock_pub else 0
    late: list[float] = []
    while True:
        wall0 = time.monotonic()
        next_clock = start
        for topic, t, data in msgs:
            target = wall0 + (t - start) * 1e-9 / args.rate
            while True:
                if stop['signal'] is not None:
                    return counts, late
                now = time.monotonic()
                if clock_pub is not None:
                    bag_now = start + int((now - wall0) * args.rate * 1e9)
                    if bag_now >= next_clock:
                        clock_pub.publish(Clock(clock=from_ns(min(bag_now, t))))
                        next_clock = bag_now + clock_period
                if now >= target:
                    break
                time.sleep(min(target - now, 0.0005))
            pubs[topic].publish(data)
            late.append(time.monotonic() - target)
            counts[remap.get(topic, topic)] += 1
        if not args.loop:
            for pub in pubs.values():  # reliable: let the last messages be delivered
                pub.wait_for_all_acked(Duration(seconds=2.0))
            return counts, late


def main(argv: list[str] | None = None) -> int:
    """Play a bag; the exit code."""
    import rclpy
    from rclpy.utilities import remove_ros_args

    from ethd_ros.node_main import init_with_stop_flag

    raw = sys.argv if argv is None else ['play', *argv]
    args = parse_args(remove_ros_args(raw)[1:])
    stop = init_with_stop_flag(raw)
    node = rclpy.create_node('ethd_player')
    try:
        counts, late = play(node, args, stop)
    except BagError as exc:
        print(f'play: error: {exc}', file=sys.stderr)
        return 2
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    print(f'played {args.bag}: ' + ', '.join(f'{t} {n}' for t, n in sorted(counts.items())))
    late.sort()
    if late:
        print(f'publish lateness: p50 {late[len(late) // 2] * 1e3:.3f} ms, p99 '
              f'{late[int(len(late) * 0.99)] * 1e3:.3f} ms, max {late[-1] * 1e3:.3f} ms')
    return 0


def entry() -> None:
    """Console-script entry point."""
    sys.exit(main())
