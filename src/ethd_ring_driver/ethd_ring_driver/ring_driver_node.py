"""
The /ethd_ring_driver node: raw counts of the ring's 16 IR proximity sensors on /ethd/proximity.

Backends (parameter ``backend``):

- ``sim``: samples :class:`RingSensors` at the true finger pose of ``/ethd/finger_truth``.
  Real time: a ``rate`` Hz timer reads the latest truth (nothing is published while it is
  older than ``truth_timeout``). Lockstep: on the truth of tick k, a scan is taken when one is
  due (the same schedule as the headless runner) and stamped with the tick's time.
- ``serial``: frames of the ring's microcontrollers from ``port`` (format in
  :mod:`ethd_ring_driver.serial_protocol`); bad frames are counted, reported, never published.
"""

from __future__ import annotations

import math
import time

import numpy as np
from rclpy.node import Node

from ethd_device.device import CONTROL_RATE, RING_RADIUS, SENSOR_COUNT, SENSOR_RATE
from ethd_device.ring_sensors import RingSensors, scan_due
from ethd_msgs.msg import FingerTruth, ProximityScan
from ethd_ros.node_main import run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.qos import stream_qos
from ethd_ros.ready import ReadyAnnouncer
from ethd_ros.stamps import from_ns, to_ns

PARAMS = [
    Param('backend', 'sim', 'sim: model the sensors at the simulated finger; serial: read the '
          "ring's frames from a serial port", choices=('sim', 'serial'), read_only=True),
    Param('timing', 'realtime', 'realtime: timer at rate Hz; lockstep: one scan per due sim '
          'tick', choices=('realtime', 'lockstep'), read_only=True),
    Param('rate', float(SENSOR_RATE), 'Hz, scan rate of the sim backend', lo=1.0, hi=5000.0,
          read_only=True),
    Param('control_rate', float(CONTROL_RATE), 'Hz, control tick rate (lockstep scan '
          'schedule)', lo=1.0, hi=100000.0, read_only=True),
    Param('ring_radius', RING_RADIUS, 'm, radius of the circle the sensors sit on', lo=0.001,
          hi=0.1, read_only=True),
    Param('sensor_count', SENSOR_COUNT, 'sensors on the ring', lo=3, hi=64, read_only=True),
    Param('noise', True, 'sim backend: add the sensor noise model', read_only=True),
    Param('seed', 0, 'sim backend: seed of the noise generator', lo=0, hi=2**31 - 1,
          read_only=True),
    Param('truth_timeout', 0.05, 's, sim backend in real time: no scan while the ground truth is '
          'older than this', lo=0.001, hi=10.0),
    Param('port', '/dev/ttyACM0', 'serial backend: device path or pyserial URL', read_only=True),
    Param('baud', 1000000, 'serial backend: baud rate', lo=1200, hi=20000000, read_only=True),
    Param('poll_period', 0.001, 's, serial backend: how often the port is read', lo=0.0001,
          hi=0.1, read_only=True),
]


class RingDriverNode(Node):
    """Thin adapter around the sensor model (sim) or the serial decoder (hardware)."""

    def __init__(self) -> None:
        """Declare parameters, open the backend."""
        super().__init__('ethd_ring_driver')
        self.params = p = NodeParams(self, PARAMS)
        self.lockstep = p['timing'] == 'lockstep'
        self.sensors = RingSensors(ring_radius=p['ring_radius'], count=p['sensor_count'])
        self.angles = [float(a) for a in self.sensors.angles]
        self.rng = np.random.default_rng(p['seed']) if p['noise'] else None
        self.pub = self.create_publisher(ProximityScan, '/ethd/proximity',
                                         stream_qos(self.lockstep))
        self.seq = 0
        self.serial = None
        self._truth: FingerTruth | None = None
        self._truth_wall = -math.inf
        self._last_truth_stamp = -1
        if p['backend'] == 'serial':
            from ethd_ring_driver.serial_backend import SerialRing
            self.serial = SerialRing(p['port'], p['baud'], p['sensor_count'])
            self._reported = (0, 0, 0)
            self.create_timer(p['poll_period'], self._poll_serial)
            self.create_timer(1.0, self._report_serial)
        else:
            self.create_subscription(FingerTruth, '/ethd/finger_truth', self._on_truth,
                                     stream_qos(self.lockstep))
            if not self.lockstep:
                self.create_timer(1.0 / p['rate'], self._sample)
        self.announcer = ReadyAnnouncer(self, lambda: list(self.subscriptions))
        self.get_logger().info(f"backend {p['backend']}, timing {p['timing']}")

    def _publish(self, stamp_ns: int, counts: list[int] | np.ndarray) -> None:
        msg = ProximityScan(seq=self.seq, counts=[int(c) for c in counts], angles=self.angles,
                            ring_radius=float(self.params['ring_radius']))
        msg.header.stamp = from_ns(stamp_ns)
        msg.header.frame_id = 'ring'
        self.pub.publish(msg)
        self.seq += 1

    # --- sim backend --------------------------------------------------------------------------
    def _read(self, truth: FingerTruth) -> np.ndarray | None:
        pos = (truth.position_ring.x, truth.position_ring.y)
        if not (math.isfinite(pos[0]) and math.isfinite(pos[1]) and math.isfinite(truth.radius)
                and truth.radius > 0):
            self.get_logger().warning('ignoring finger truth with NaN/inf or bad radius',
                                      throttle_duration_sec=1.0)
            return None
        return self.sensors.read(pos, truth.radius, self.rng)

    def _on_truth(self, msg: FingerTruth) -> None:
        if not self.lockstep:
            self._truth, self._truth_wall = msg, time.monotonic()
            return
        stamp = to_ns(msg.header.stamp)
        if stamp <= self._last_truth_stamp:
            return  # re-sent step: its scan (if any) went out already
        self._last_truth_stamp = stamp
        k = int(round(stamp * self.params['control_rate'] / 1e9))
        if scan_due(k, self.params['control_rate'], self.params['rate']):
            counts = self._read(msg)
            if counts is not None:
                self._publish(stamp, counts)

    def _sample(self) -> None:
        if self._truth is None:
            return
        if time.monotonic() - self._truth_wall > self.params['truth_timeout']:
            self.get_logger().warning('finger truth is stale: no scans published',
                                      throttle_duration_sec=2.0)
            return
        counts = self._read(self._truth)
        if counts is not None:
            self._publish(self.get_clock().now().nanoseconds, counts)

    # --- serial backend -----------------------------------------------------------------------
    def _poll_serial(self) -> None:
        for frame in self.serial.poll():
            self._publish(self.get_clock().now().nanoseconds, frame.counts)

    def _report_serial(self) -> None:
        s = self.serial.decoder.stats
        now = (s.bad_crc, s.bad_length, s.garbage_bytes)
        if now != self._reported:
            self.get_logger().warning(
                f'serial: {s.frames} frames, {s.bad_crc} bad CRC, {s.bad_length} bad length, '
                f'{s.garbage_bytes} garbage bytes skipped, {s.lost} lost (seq gaps)')
            self._reported = now

    def close(self) -> None:
        """Close the serial port."""
        if self.serial is not None:
            self.serial.close()


def main(args: list[str] | None = None) -> None:
    """Run the ring driver node."""
    run_node(RingDriverNode, args)
