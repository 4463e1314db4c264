"""
The simulation backend: the ring's sensors modelled at the simulated finger.

Takes the sim's ground truth (``ethd/finger_truth``, one per sim step) and scans at ``rate``
Hz, each stamped with the time of the step it was taken at. Lockstep: subscribed, a scan at
the first step at or after each sampling instant (step k, :func:`scan_due`: the headless
runner's schedule exactly). Real time: polled at ``rate`` Hz of the wall clock, as the ring's
own sampling clock would (:class:`~ethd_ros.polled.PolledSubscription`: no wake-up per 1 kHz
truth), a scan of the newest step. Either way a scan is never taken from a stale truth: when
the sim stops, the scans stop. With ``latency`` > 0 a scan is held and
published at the first step at least ``latency`` after its sampling (whole steps, as the
headless runner does), stamped with its sampling time.
"""

from __future__ import annotations

from collections import deque
import math
from typing import Any

import numpy as np
from rclpy.qos import QoSProfile

from ethd_device.ring_sensors import RingSensors, latency_ticks, scan_due
from ethd_msgs.msg import FingerTruth
from ethd_ring_driver.backend import Publish
from ethd_ros.params import NodeParams, Param
from ethd_ros.polled import PolledSubscription
from ethd_ros.qos import stream_qos
from ethd_ros.stamps import to_ns
from ethd_ros.throttle import Throttled
from ethd_ros.wire import subscribe

PARAMS = [
    Param('noise', True, 'sim backend: add the sensor noise model', read_only=True),
    Param('seed', 0, 'sim backend: seed of the noise generator', lo=0, hi=2**31 - 1,
          read_only=True),
    Param('noise_scale', 1.0, "sim backend: multiplies the noise model's standard deviation "
          "(1: the model's; the paper profile: 5, its +-0.3 mm centre precision)", lo=0.0,
          hi=100.0, read_only=True),
    Param('latency', 0.0, "s, sim backend: from a scan's sampling to its publication (whole "
          'sim steps)', lo=0.0, hi=0.1, read_only=True),
]


class SimBackend:
    """Scans of :class:`RingSensors` at the true finger pose."""

    def __init__(self, node: object, params: NodeParams, publish: Publish) -> None:
        """Subscribe the ground truth."""
        self.node = node
        self.params = params
        self.publish = publish
        self.lockstep = params['timing'] == 'lockstep'
        self.sensors = RingSensors(ring_radius=params['ring_radius'],
                                   count=params['sensor_count'])
        self.rng = np.random.default_rng(params['seed']) if params['noise'] else None
        self._last_stamp = -1
        self._lag_ns = int(round(latency_ticks(params['latency'], params['control_rate'])
                                 * 1e9 / params['control_rate']))
        self._held: deque[tuple[int, Any]] = deque()  # (sampling stamp, counts)
        self._warn = Throttled(node.get_logger().warning, 1.0)
        qos = stream_qos(self.lockstep)
        self.truth: PolledSubscription | None = None
        if self.lockstep:
            subscribe(node, FingerTruth, 'ethd/finger_truth', self._on_truth, qos)
        else:
            self.truth = PolledSubscription(node, FingerTruth, 'ethd/finger_truth', QoSProfile(
                depth=1, reliability=qos.reliability, durability=qos.durability))
            node.create_timer(1.0 / params['rate'], self._poll)

    def subscriptions(self) -> list[Any]:
        """The polled subscription (for the node's readiness)."""
        return [self.truth] if self.truth is not None else []

    def _poll(self) -> None:
        """Real time: a scan of the newest truth, if a new one came."""
        got = self.truth.take() if self.truth is not None else []
        if not got:
            return
        try:
            msg = self.truth.decode(got[-1])
        except Exception:  # noqa: BLE001 - rosbags raises several types for bad CDR
            self._warn('ignoring an undecodable finger truth')
            return
        self._on_truth(msg)

    def _due(self, stamp: int) -> bool:
        p = self.params
        if self.lockstep:
            k = int(round(stamp * p['control_rate'] / 1e9))
            return scan_due(k, p['control_rate'], p['rate'])
        return True  # real time: polled at the scan rate

    def _on_truth(self, msg: Any) -> None:
        stamp = to_ns(msg.header.stamp)
        if stamp <= self._last_stamp:
            return  # a re-sent step: its scan (if any) went out already
        self._last_stamp = stamp
        while self._held and self._held[0][0] + self._lag_ns <= stamp:
            self.publish(*self._held.popleft())
        if not self._due(stamp):
            return
        pos = (msg.position_ring.x, msg.position_ring.y)
        if not (math.isfinite(pos[0]) and math.isfinite(pos[1]) and math.isfinite(msg.radius)
                and msg.radius > 0):
            self._warn('ignoring finger truth with NaN/inf or bad radius')
            return
        counts = self.sensors.read(pos, msg.radius, self.rng, self.params['noise_scale'])
        if self._lag_ns > 0:
            self._held.append((stamp, counts))
        else:
            self.publish(stamp, counts)

    def close(self) -> None:
        """Release the polled subscription."""
        if self.truth is not None:
            self.truth.destroy()
