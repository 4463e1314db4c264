"""
The input side of a control-chain node: one tick per step of the sim's ``joint_states``.

Every node downstream of the sim (estimator, virtual environment, controller) runs the same
way in both timings: the joint state of step k opens tick k, the node's other inputs stamped
with the same time are collected in a :class:`~ethd_ros.tick_gate.TickGate`, and the tick is
handed to the node once they are all in (or, missing, after a timeout: the node then reports
them stale). The chain is event driven: one clock, the sim's (on a real device the motor
driver's), paces the loop, and the latency is the chain's, not a timer's phase.

- ``lockstep``: the sim waits for the torque of step k before it publishes step k+1, so no
  tick ever supersedes another; a missing input is released after ``lockstep_timeout`` s of
  wall time; a step the sim re-sends (its torque was lost) makes the node re-send its output.
- ``realtime``: a tick still waiting when a later one is complete is dropped (its inputs will
  never come); a missing input is released after ``tick_timeout`` s, so a dead upstream node
  gives stale inputs, hence zero torque, within that time.

Every message's arrival time (``time.monotonic()``) is recorded with it (``tick.arrived``):
in real time a node must not judge freshness by the sender's stamp alone (a sender's clock can
be ahead); :func:`arrival_ages` gives how long ago each input of a tick arrived.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
import math
import time
from typing import Any

from rclpy.node import Node
from sensor_msgs.msg import JointState

from ethd_ros.params import NodeParams, Param
from ethd_ros.qos import stream_qos
from ethd_ros.stamps import to_ns
from ethd_ros.tick_gate import Tick, TickGate
from ethd_ros.wire import WirePublisher, subscribe

TIMINGS = ('realtime', 'lockstep')
#: The joint-state topic that opens every tick (relative: namespaced with the node).
TRIGGER_TOPIC = 'joint_states'
#: Name of the trigger's message in :attr:`Tick.inputs`.
TRIGGER = 'joints'


def timing_params(what: str = 'its inputs') -> list[Param]:
    """
    The timing parameters every node of the graph declares.

    :param what: the inputs a tick waits for, for the descriptions.
    """
    return [
        Param('timing', 'realtime', 'realtime: wall clock, the sim does not wait; lockstep: sim '
              "time, the sim waits for each step's torque", choices=TIMINGS, read_only=True),
        Param('lockstep_timeout', 0.5, f's of wall time a lockstep tick waits for {what}',
              lo=0.001, hi=60.0, read_only=True),
        Param('tick_timeout', 0.005, f's of wall time a real-time tick waits for {what} '
              '(then it runs with them missing: stale)', lo=1e-4, hi=1.0, read_only=True),
    ]


def arrival_ages(tick: Tick, now: float | None = None) -> dict[str, float]:
    """
    How long ago (s, wall clock) each input of ``tick`` arrived; inputs without a record: inf.

    :param now: ``time.monotonic()`` reading; default: now.
    """
    now = time.monotonic() if now is None else now
    return {name: now - tick.arrived[name] if name in tick.arrived else math.inf
            for name in tick.inputs}


class TickInputs:
    """Subscriptions of one node's tick inputs, and the release of complete ticks."""

    def __init__(self, node: Node, params: NodeParams, on_tick: Callable[[Tick], None],
                 inputs: dict[str, tuple[type, str]] | None = None,
                 required: Callable[[int], frozenset[str]] | None = None,
                 delays: dict[str, int] | None = None) -> None:
        """
        Subscribe the trigger and ``inputs``.

        :param params: the node's parameters (with :func:`timing_params`).
        :param on_tick: called with each released tick; ``tick.inputs`` holds the messages
            by name, the joint state as :data:`TRIGGER`.
        :param inputs: name -> (message type, relative topic) of the stamped inputs a tick
            waits for (each message must carry a ``header``). Messages arrive as rosbags
            objects (:mod:`ethd_ros.wire`).
        :param required: the input names tick ``stamp`` (ns) needs; default: all of ``inputs``.
        :param delays: name -> ns: that input, stamped t, belongs to the tick of t + delay (a
            measurement delivered that long after its sampling); default 0.
        """
        self.node = node
        self.lockstep = params['timing'] == 'lockstep'
        self.gate = TickGate(params['lockstep_timeout'] if self.lockstep
                             else params['tick_timeout'], supersede=not self.lockstep)
        names = frozenset(inputs or {})
        self._required = required or (lambda _stamp: names)
        self._on_tick = on_tick
        self._delays = dict(delays or {})
        self._sent: tuple[int, tuple[tuple[WirePublisher, Any], ...]] | None = None
        #: joint states whose stamp was not after the last tick's: a re-send (lockstep), or in
        #: real time a second, interleaved source
        self.regressions = 0
        qos = stream_qos(self.lockstep)
        subscribe(node, JointState, TRIGGER_TOPIC, self._on_trigger, qos)
        for name, (msg_type, topic) in (inputs or {}).items():
            subscribe(node, msg_type, topic, partial(self._on_input, name), qos)
        node.create_timer(0.05, self.release)  # timeouts while no message comes

    def sent(self, stamp: int, *outputs: tuple[WirePublisher, Any]) -> None:
        """Remember the (publisher, message) pairs of tick ``stamp`` for a lockstep re-send."""
        if self.lockstep:
            self._sent = (stamp, outputs)

    def _on_trigger(self, msg: Any) -> None:
        stamp = to_ns(msg.header.stamp)
        state = self.gate.open(stamp, self._required(stamp), time.monotonic())
        if state == 'duplicate':
            self.regressions += 1
            if self._sent is not None and self._sent[0] == stamp:
                for pub, out in self._sent[1]:
                    pub.publish(out)
            return
        self.gate.put(TRIGGER, stamp, msg, time.monotonic())
        self.release()

    def _on_input(self, name: str, msg: Any) -> None:
        self.gate.put(name, to_ns(msg.header.stamp) + self._delays.get(name, 0), msg,
                      time.monotonic())
        self.release()

    def release(self) -> None:
        """Hand every complete (or timed-out) tick to the node, oldest first."""
        for tick in self.gate.pop(time.monotonic()):
            self._on_tick(tick)
