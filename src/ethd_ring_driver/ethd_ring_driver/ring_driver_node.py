"""
The /ethd_ring_driver node: raw counts of the ring's 16 IR proximity sensors on ``ethd/proximity``.

The counts come from a backend (parameter ``backend``, :mod:`ethd_ring_driver.backend`):

- ``sim`` (:mod:`ethd_ring_driver.sim_backend`): the sensor model sampled at the simulated
  finger of ``ethd/finger_truth``, at ``rate`` Hz of the sim's steps;
- ``serial`` (:mod:`ethd_ring_driver.serial_backend`): frames of the ring's microcontrollers
  from ``port``; bad frames are counted, reported, never published.

Relative names: ``/ethd/...`` in the root namespace.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from rclpy.node import Node

from ethd_device.device import CONTROL_RATE, RING_RADIUS, SENSOR_COUNT, SENSOR_RATE
from ethd_device.ring_sensors import RingSensors
from ethd_msgs.msg import ProximityScan
from ethd_ring_driver.backend import BACKENDS, RingBackend, backend_class, backend_params
from ethd_ros.node_main import SENSING_PRIORITY, run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.ready import ReadyAnnouncer
from ethd_ros.ticks import timing_params
from ethd_ros.wire import M, WirePublisher, header


def node_params() -> list[Param]:
    """The node's parameters, with those of every registered backend."""
    specs = [
        Param('backend', 'sim', 'where the counts come from: ' + ', '.join(BACKENDS) +
              " (sim: the sensor model at the simulated finger; serial: the ring's frames "
              'from a serial port)', choices=tuple(BACKENDS), read_only=True),
        Param('rate', float(SENSOR_RATE), 'Hz, scan rate of the sim backend', lo=1.0,
              hi=5000.0, read_only=True),
        Param('control_rate', float(CONTROL_RATE), "Hz, the sim's step rate (lockstep scan "
              'schedule)', lo=1.0, hi=100000.0, read_only=True),
        Param('ring_radius', RING_RADIUS, 'm, radius of the circle the sensors sit on',
              lo=0.001, hi=0.1, read_only=True),
        Param('sensor_count', SENSOR_COUNT, 'sensors on the ring', lo=3, hi=64,
              read_only=True),
        *[s for s in timing_params() if s.name == 'timing'],
    ]
    for name in BACKENDS:
        specs += backend_params(name)
    return specs


#: The parameters with the built-in backends' (the node re-reads the registry when it starts).
PARAMS = node_params()


class RingDriverNode(Node):
    """Thin adapter: a backend's scans -> ProximityScan messages."""

    def __init__(self) -> None:
        """Declare parameters, open the backend."""
        super().__init__('ethd_ring_driver')
        self.params = p = NodeParams(self, node_params())
        self.lockstep = p['timing'] == 'lockstep'
        self.loop_priority = 0 if self.lockstep else SENSING_PRIORITY
        sensors = RingSensors(ring_radius=p['ring_radius'], count=p['sensor_count'])
        self.angles = np.asarray(sensors.angles, dtype=float)
        self.pub = WirePublisher(self, ProximityScan, 'ethd/proximity', self.lockstep)
        self.seq = 0
        self.backend: RingBackend = backend_class(p['backend'])(self, p, self._publish)
        extra = getattr(self.backend, 'subscriptions', lambda: [])
        self.announcer = ReadyAnnouncer(self, lambda: [*self.subscriptions, *extra()])
        self.get_logger().info(f"backend {p['backend']}, timing {p['timing']}")

    def _publish(self, stamp_ns: int, counts: Sequence[int]) -> None:
        msg = M.ProximityScan(header=header(stamp_ns, 'ring'), seq=self.seq,
                              counts=np.asarray(counts, dtype=np.uint16), angles=self.angles,
                              ring_radius=float(self.params['ring_radius']))
        self.pub.publish(msg)
        self.seq += 1

    def close(self) -> None:
        """Release the backend."""
        self.backend.close()


def main(args: list[str] | None = None) -> None:
    """Run the ring driver node."""
    run_node(RingDriverNode, args)
