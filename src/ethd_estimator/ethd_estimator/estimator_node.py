"""
The /ethd_estimator node: proximity scans (300 Hz) -> the finger's Kalman state, per scan.

Subscribes ``ethd/proximity`` and ``joint_states``: the latter polled, not ticked on
(:class:`~ethd_ros.polled.PolledSubscription`: the joint states that came since the last scan
are taken at each scan, and the one of the scan's sampling gives the ring pose by forward
kinematics of the encoder angles; no wake-up per 1 kHz joint state). Publishes ``ethd/finger`` once
per scan (300 Hz), stamped with the scan's delivery step (its sampling + ``sensor_latency``):
the Kalman state predicted to that step and updated with the scan, with its covariance, the
last measurement and the ring pose at the scan. The controller extrapolates it to each 1 kHz
tick (:func:`ethd_estimator.estimator.finger_at`): only the sim and the controller exchange
messages at 1 kHz (relative names: ``/ethd/...`` in the root namespace).

Real time: a scan is fused as it comes, with the ring pose of the newest joint state at or
before its sampling, carried to the sampling at its joint velocities (late joint states, e.g.
through a relay, would otherwise misplace the finger by the ring's speed times their delay).
Lockstep: a scan waits for the joint state of its sampling step (looked
for again every millisecond, at most ``lockstep_timeout`` s of wall time; then the newest
before it is used), so that the state is the headless runner's exactly
(:mod:`ethd_device.step_inputs`).
"""

from __future__ import annotations

from collections import deque
import math
import time
from typing import Any

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState

from ethd_device.device import CONTROL_RATE, DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.five_bar import ring_position_at
from ethd_device.joints import by_name
from ethd_device.ring_sensors import latency_ticks
from ethd_estimator.estimator import (
    CIRCLE_MODELS,
    FRAMES,
    EstimatorConfig,
    FingerEstimator,
    FingerSnapshot,
    Scan,
    finger_at,
)
from ethd_msgs.msg import FingerState, ProximityScan
from ethd_ros.node_main import SENSING_PRIORITY, run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.polled import PolledSubscription, cdr_stamp
from ethd_ros.qos import stream_qos
from ethd_ros.ready import ReadyAnnouncer
from ethd_ros.stamps import to_ns
from ethd_ros.throttle import Throttled
from ethd_ros.ticks import TRIGGER_TOPIC, timing_params
from ethd_ros.wire import M, WirePublisher, header, point, subscribe, vec

METHOD_IDS = {'polygon': FingerState.METHOD_POLYGON, 'circle_fit': FingerState.METHOD_CIRCLE_FIT}
#: s a lockstep scan looks for its step's joint state before it waits on a timer
LOCKSTEP_JOINT_WAIT = 0.005
#: joint states kept for the taking between two scans (3-4 at 1 kHz and 300 Hz)
JOINT_HISTORY = 50
FRAME_IDS = {'base': FingerState.FRAME_BASE, 'ring': FingerState.FRAME_RING}
D = EstimatorConfig()

PARAMS = [
    Param('method', D.method, 'circle_fit: least-squares circle (also estimates the radius; '
          'less biased with the finger against the ring); polygon: centre of the polygon of '
          'the contour points (the paper)',
          choices=tuple(METHOD_IDS)),
    Param('circle_model', D.circle_model, "circle fit's data: sensors: each reading on its "
          "sensor's ray through the estimator's model of the ring (saturated sensors "
          'one-sided); points: the contour points (R_r - d_i) e_i', choices=CIRCLE_MODELS),
    Param('min_sensors', D.min_sensors, 'fewest usable sensors for a scan to be used', lo=3,
          hi=64),
    Param('accel_std', D.accel_std, 'm/s^2, Kalman process noise (white acceleration)',
          lo=1e-6, hi=1e4, read_only=True),
    Param('meas_std', D.meas_std, 'm, Kalman measurement noise', lo=1e-9, hi=0.1,
          read_only=True),
    Param('ring_radius', D.ring_radius, 'm, radius of the sensor circle', lo=0.001, hi=0.1,
          read_only=True),
    Param('rate', float(CONTROL_RATE), "Hz, the control rate (the Kalman filter's period, "
          "the sim's steps)", lo=1.0, hi=100000.0, read_only=True),
    Param('sensor_count', D.sensor_count, "sensors on the ring (the ring driver's): a scan of "
          'another size is rejected', lo=3, hi=64, read_only=True),
    Param('frame', D.frame, 'Kalman frame: base: X_f/0 = X_r/0(scan) + X_f/r(scan) is '
          "filtered; ring: X_f/r is filtered (the paper: the sensors' measurement, "
          'extrapolated) and position_ring is its extrapolation', choices=FRAMES,
          read_only=True),
    Param('sensor_latency', 0.0, "s from a scan's sampling to its delivery (lockstep "
          "schedule: the ring driver's latency)", lo=0.0, hi=0.1, read_only=True),
    *timing_params('its joint state'),
]


def _config(v: dict) -> EstimatorConfig:
    try:
        return EstimatorConfig(method=v['method'], circle_model=v['circle_model'],
                               ring_radius=v['ring_radius'],
                               dt=1.0 / v['rate'], accel_std=v['accel_std'],
                               meas_std=v['meas_std'], min_sensors=v['min_sensors'],
                               sensor_count=v['sensor_count'], frame=v['frame'])
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


#: s, the farthest a joint state is carried (at its velocities) to a scan's sampling; an older
#: one is used as it is (the controller's timing guard sees its age)
RING_AHEAD_MAX = 0.05


def ring_at(geometry: Any, msg: Any, ahead: float) -> tuple[float, float] | None:
    """
    The ring centre ``ahead`` s after a JointState's stamp; None when its angles are not valid.

    The scan is fused with the ring pose at its own sampling: a joint state stamped before it
    (the joint states come late, e.g. through a relay) is carried there at its velocities
    (:func:`~ethd_device.five_bar.ring_position_at`), up to :data:`RING_AHEAD_MAX`.
    """
    j = by_name(msg.name, msg.position, msg.velocity)
    if not all(math.isfinite(v) for v in j.position):
        return None
    if not abs(ahead) <= RING_AHEAD_MAX:
        ahead = 0.0
    return ring_position_at(geometry, j.position, j.velocity, ahead)


class EstimatorNode(Node):
    """Thin adapter around :class:`FingerEstimator`."""

    def __init__(self) -> None:
        """Declare parameters, subscribe."""
        super().__init__('ethd_estimator')
        self.params = p = NodeParams(self, PARAMS, validate=_config, apply=self._apply)
        self.est = FingerEstimator(_config(p.values))
        self.geometry = DeviceParams().geometry
        self.lockstep = p['timing'] == 'lockstep'
        self.loop_priority = 0 if self.lockstep else SENSING_PRIORITY
        self.pub = WirePublisher(self, FingerState, 'ethd/finger', self.lockstep)
        self.seq = 0
        self.bad_scans = 0
        self._warn_scan = Throttled(self.get_logger().warning, 1.0)
        # (stamp, raw CDR) of the joint states taken so far, decoded when a scan needs one
        self._joints: deque[tuple[int, bytes]] = deque(maxlen=500)
        self._waiting: deque[tuple[Any, float]] = deque()  # lockstep: scans without their joints
        self._retry: Any = None  # lockstep: the timer looking for a waiting scan's joints
        rate = p['rate']
        self._lag_ns = int(round(latency_ticks(p['sensor_latency'], rate) * 1e9 / rate))
        self._last_stamp = -1
        qos = stream_qos(self.lockstep)
        depth = QoSProfile(depth=JOINT_HISTORY, reliability=qos.reliability,
                           durability=qos.durability)
        self.joints = PolledSubscription(self, JointState, TRIGGER_TOPIC, depth)
        subscribe(self, ProximityScan, 'ethd/proximity', self._on_scan, qos)
        self.announcer = ReadyAnnouncer(self, lambda: [*self.subscriptions, self.joints])

    def close(self) -> None:
        """Release the polled subscription."""
        self.joints.destroy()

    def _apply(self, values: dict, changed: set[str]) -> None:
        # method and min_sensors: the Kalman state is kept, the next scan uses the new config
        self.est.config = _config(values)

    # --- inputs -------------------------------------------------------------------------------
    def _valid_scan(self, msg: Any) -> bool:
        n = len(msg.counts)
        ok = (n >= 3 and len(msg.angles) == n and all(math.isfinite(a) for a in msg.angles))
        if not ok:
            self.bad_scans += 1
            self._warn_scan(
                f'ignoring malformed proximity scan seq {msg.seq}: {n} counts, '
                f'{len(msg.angles)} angles (need >= 3, equal, finite)')
        return ok

    def _take_joints(self) -> None:
        """The joint states that came since the last look, in stamp order (re-sends dropped)."""
        for data in self.joints.take():
            stamp = cdr_stamp(data)
            if stamp is None or (self._joints and stamp <= self._joints[-1][0]):
                continue
            self._joints.append((stamp, data))

    def _on_scan(self, msg: Any) -> None:
        if not self._valid_scan(msg):
            return
        self._take_joints()
        stamp = to_ns(msg.header.stamp)
        if self.lockstep and not self._waiting and not self._joints_at(stamp):
            # the sim sent the step's joint state before the truth this scan was taken from:
            # it is landing in the polled queue now (no executor needed to take it)
            end = time.monotonic() + LOCKSTEP_JOINT_WAIT
            while not self._joints_at(stamp) and time.monotonic() < end:
                time.sleep(2e-5)
                self._take_joints()
        if self.lockstep and (self._waiting or not self._joints_at(stamp)):
            self._waiting.append((msg, time.monotonic()))
            if self._retry is None:
                self._retry = self.create_timer(0.001, self._flush_waiting)
            return
        self._fuse(msg)

    def _flush_waiting(self) -> None:
        """Lockstep: fuse the waiting scans whose joint state came (or timed out)."""
        self._take_joints()
        timeout = self.params['lockstep_timeout']
        while self._waiting:
            msg, since = self._waiting[0]
            if not self._joints_at(to_ns(msg.header.stamp)):
                if time.monotonic() - since < timeout:
                    return
                self._warn_scan(f'no joint state at the sampling of scan seq {msg.seq}: '
                                'fused with the newest before it')
            self._fuse(self._waiting.popleft()[0])
        self.destroy_timer(self._retry)
        self._retry = None

    def _joints_at(self, stamp: int) -> bool:
        return bool(self._joints) and self._joints[-1][0] >= stamp

    def _ring_at_stamp(self, stamp: int) -> tuple[float, float]:
        """
        Ring pose at ``stamp`` from the newest valid joint state at or before it (else the oldest).

        Carried from that joint state's stamp to ``stamp`` at its joint velocities
        (:func:`ring_at`): nothing changes when it is the scan's own step (lockstep, and real
        time with the joint states on time), and a ring pose of late joint states does not
        misplace the finger by the ring's speed times their delay.
        """
        joints = self._joints
        i = len(joints) - 1
        while i > 0 and joints[i][0] > stamp:  # by the stamps alone: one message decoded
            i -= 1
        for j in [*range(i, -1, -1), *range(i + 1, len(joints))]:
            try:
                ring = ring_at(self.geometry, self.joints.decode(joints[j][1]),
                               (stamp - joints[j][0]) * 1e-9)
            except Exception:  # noqa: BLE001 - rosbags raises several types for bad CDR
                ring = None
            if ring is not None:
                return ring
        return (math.nan, math.nan)

    # --- the state, per scan ------------------------------------------------------------------
    def _fuse(self, msg: Any) -> None:
        sampled = to_ns(msg.header.stamp)
        stamp = sampled + self._lag_ns
        if stamp <= self._last_stamp:
            return  # a re-sent or out-of-order scan: fused already
        self._last_stamp = stamp
        ring = self._ring_at_stamp(sampled)
        scan = Scan(np.asarray(msg.counts, dtype=np.uint16), np.asarray(msg.angles), ring,
                    sampled * 1e-9)
        self._publish(stamp, self.est.update(stamp * 1e-9, scan))

    def _publish(self, stamp: int, snap: FingerSnapshot) -> None:
        fe = finger_at(snap, snap.stamp, snap.ring, (math.nan, math.nan))
        ring = snap.frame == 'ring'
        nan = math.nan
        msg = M.FingerState(
            header=header(stamp, 'base'), seq=self.seq, valid=bool(snap.valid),
            position_ring=point(snap.x, snap.y) if ring else point(snap.meas_x, snap.meas_y),
            position_base=point(fe.x, fe.y),
            velocity=vec(nan, nan) if ring else vec(snap.vx, snap.vy),
            radius=float(snap.radius),
            measurement_age=float(fe.age) if snap.valid else math.inf,
            method=METHOD_IDS[self.est.config.method], sensors_used=int(snap.used),
            fit_residual=float(snap.residual), frame=FRAME_IDS[snap.frame],
            velocity_ring=vec(snap.vx, snap.vy) if ring else vec(nan, nan),
            covariance=np.asarray(snap.covariance, dtype=float),
            ring_position=point(*snap.ring))
        self.pub.publish(msg)
        self.seq += 1


def main(args: list[str] | None = None) -> None:
    """Run the estimator node."""
    run_node(EstimatorNode, args)
