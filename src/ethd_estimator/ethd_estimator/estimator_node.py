"""
The /ethd_estimator node: proximity scans (300 Hz) -> finger estimate at the 1 kHz control rate.

Subscribes ``/ethd/proximity`` and ``/joint_states`` (the ring pose at each scan, by forward
kinematics of the encoder angles). Publishes ``/ethd/finger`` once per control tick: the
Kalman prediction, with every scan that arrived since the last tick fused in order.

Real time: a ``rate`` Hz wall timer. Lockstep: tick k runs when ``/joint_states`` of step k and,
when a scan is due at k (same schedule as the ring driver), that scan have come.
"""

from __future__ import annotations

from collections import deque
import math
import time

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ethd_device.device import CONTROL_RATE, RING_RADIUS, SENSOR_RATE, DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.five_bar import ring_position
from ethd_device.ring_sensors import scan_due
from ethd_estimator.estimator import EstimatorConfig, FingerEstimate, FingerEstimator, Scan
from ethd_msgs.msg import FingerState, ProximityScan
from ethd_ros.node_main import run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.qos import stream_qos
from ethd_ros.ready import ReadyAnnouncer
from ethd_ros.stamps import from_ns, point, to_ns, vec
from ethd_ros.tick_gate import TickGate

METHOD_IDS = {'polygon': FingerState.METHOD_POLYGON, 'circle_fit': FingerState.METHOD_CIRCLE_FIT}

PARAMS = [
    Param('method', 'polygon', 'polygon: centre of the polygon of the contour points (the '
          'paper); circle_fit: least-squares circle (also estimates the radius)',
          choices=('polygon', 'circle_fit')),
    Param('min_sensors', 5, 'fewest usable sensors for a scan to be used', lo=3, hi=64),
    Param('accel_std', 10.0, 'm/s^2, Kalman process noise (white acceleration)', lo=1e-6,
          hi=1e4, read_only=True),
    Param('meas_std', 1.5e-4, 'm, Kalman measurement noise', lo=1e-9, hi=0.1, read_only=True),
    Param('ring_radius', RING_RADIUS, 'm, radius of the sensor circle', lo=0.001, hi=0.1,
          read_only=True),
    Param('rate', float(CONTROL_RATE), 'Hz, estimate rate (the control rate)', lo=1.0,
          hi=100000.0, read_only=True),
    Param('sensor_rate', float(SENSOR_RATE), 'Hz, scan rate of the ring driver (lockstep '
          'schedule)', lo=1.0, hi=5000.0, read_only=True),
    Param('timing', 'realtime', 'realtime: wall-clock timer; lockstep: one tick per sim step',
          choices=('realtime', 'lockstep'), read_only=True),
    Param('lockstep_timeout', 0.5, 's of wall time a lockstep tick waits for its scan', lo=0.001,
          hi=60.0, read_only=True),
]


def _config(v: dict) -> EstimatorConfig:
    try:
        return EstimatorConfig(method=v['method'], ring_radius=v['ring_radius'],
                               dt=1.0 / v['rate'], accel_std=v['accel_std'],
                               meas_std=v['meas_std'], min_sensors=v['min_sensors'])
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


class EstimatorNode(Node):
    """Thin adapter around :class:`FingerEstimator`."""

    def __init__(self) -> None:
        """Declare parameters, subscribe, start the tick source."""
        super().__init__('ethd_estimator')
        self.params = p = NodeParams(self, PARAMS, validate=_config, apply=self._apply)
        self.est = FingerEstimator(_config(p.values))
        self.geometry = DeviceParams().geometry
        self.lockstep = p['timing'] == 'lockstep'
        qos = stream_qos(self.lockstep)
        self.pub = self.create_publisher(FingerState, '/ethd/finger', qos)
        self.create_subscription(ProximityScan, '/ethd/proximity', self._on_scan, qos)
        self.create_subscription(JointState, '/joint_states', self._on_joints, qos)
        self.announcer = ReadyAnnouncer(self, lambda: list(self.subscriptions))
        self.seq = 0
        self.bad_scans = 0
        self._scans: deque[ProximityScan] = deque(maxlen=50)
        self._joints: deque[tuple[int, tuple[float, float]]] = deque(maxlen=200)
        self._last: FingerState | None = None
        if self.lockstep:
            self.gate = TickGate(p['lockstep_timeout'])
            self.create_timer(0.05, self._release)
        else:
            self.create_timer(1.0 / p['rate'], self._realtime_tick)

    def _apply(self, values: dict, changed: set[str]) -> None:
        # method and min_sensors: the Kalman state is kept, the next scan uses the new config
        self.est.config = _config(values)

    # --- inputs -------------------------------------------------------------------------------
    def _valid_scan(self, msg: ProximityScan) -> bool:
        n = len(msg.counts)
        ok = (n >= 3 and len(msg.angles) == n and all(math.isfinite(a) for a in msg.angles))
        if not ok:
            self.bad_scans += 1
            self.get_logger().warning(
                f'ignoring malformed proximity scan seq {msg.seq}: {n} counts, '
                f'{len(msg.angles)} angles (need >= 3, equal, finite)', throttle_duration_sec=1.0)
        return ok

    def _on_scan(self, msg: ProximityScan) -> None:
        if not self._valid_scan(msg):
            return
        if self.lockstep:
            self.gate.put('scan', to_ns(msg.header.stamp), msg)
            self._release()
        else:
            self._scans.append(msg)

    def _on_joints(self, msg: JointState) -> None:
        q = tuple(msg.position[:2])
        stamp = to_ns(msg.header.stamp)
        if not self.lockstep:
            if len(q) == 2 and all(math.isfinite(v) for v in q):
                self._joints.append((stamp, q))
            return
        k = int(round(stamp * self.params['rate'] / 1e9))
        due = scan_due(k, self.params['rate'], self.params['sensor_rate'])
        state = self.gate.open(stamp, {'scan'} if due else set(), time.monotonic())
        if state == 'duplicate':
            if self._last is not None and to_ns(self._last.header.stamp) == stamp:
                self.pub.publish(self._last)
            return
        self.gate.put('joints', stamp, q)
        self._release()

    # --- ticks --------------------------------------------------------------------------------
    def _scan(self, msg: ProximityScan, ring: tuple[float, float]) -> Scan:
        return Scan(np.asarray(msg.counts, dtype=np.uint16), np.asarray(msg.angles), ring,
                    to_ns(msg.header.stamp) * 1e-9)

    def _release(self) -> None:
        for tick in self.gate.pop(time.monotonic()):
            t = tick.stamp * 1e-9
            ring = ring_position(self.geometry, tick.inputs.get('joints', ()))
            scan = tick.inputs.get('scan')
            fe = self.est.tick(t, self._scan(scan, ring) if scan is not None else None)
            self._publish(tick.stamp, fe)

    def _ring_at_stamp(self, stamp: int) -> tuple[float, float]:
        """Ring pose from the newest joint state at or before ``stamp`` (else the oldest)."""
        best = None
        for s, q in reversed(self._joints):
            best = q
            if s <= stamp:
                break
        return ring_position(self.geometry, best) if best is not None else (math.nan, math.nan)

    def _realtime_tick(self) -> None:
        now = self.get_clock().now().nanoseconds
        scans = list(self._scans)
        self._scans.clear()
        for msg in scans[:-1]:
            s = self._scan(msg, self._ring_at_stamp(to_ns(msg.header.stamp)))
            self.est.add_scan(s.counts, s.angles, s.ring_position, s.stamp)
        last = scans[-1] if scans else None
        scan = self._scan(last, self._ring_at_stamp(to_ns(last.header.stamp))) if last else None
        self._publish(now, self.est.tick(now * 1e-9, scan))

    def _publish(self, stamp: int, fe: FingerEstimate) -> None:
        msg = FingerState(seq=self.seq, valid=bool(fe.valid),
                          position_ring=point(fe.ring_x, fe.ring_y),
                          position_base=point(fe.x, fe.y), velocity=vec(fe.vx, fe.vy),
                          radius=float(fe.radius),
                          measurement_age=float(fe.age) if fe.valid else math.inf,
                          method=METHOD_IDS[self.est.config.method],
                          sensors_used=int(fe.used))
        msg.header.stamp = from_ns(stamp)
        msg.header.frame_id = 'base'
        self.pub.publish(msg)
        self._last = msg
        self.seq += 1


def main(args: list[str] | None = None) -> None:
    """Run the estimator node."""
    run_node(EstimatorNode, args)
