"""
The /ethd_drive node: the motors of a real device in the sim's place, paced by the drives.

Subscribes ``ethd/joint_torques`` (sensor_msgs/JointState, effort = N.m, by joint name) and
publishes ``joint_states`` once per drive cycle: the joint angles from the encoders (counts ->
rad through the device file's counts per revolution, gear ratio, direction and calibration
offset), the drives' velocities, and as effort the set-point the drives applied over the cycle
that just ended, in N.m exactly as it was sent (the command's value after the limits below;
the drive's INTEGER16 quantisation of 0x6071 is not in it), stamped with the cycle's sampling
time. So the controller finds the command it computed among its recent ones and measures the
whole loop's delay, the bus included, as it does with the sim (the drive's report,
:mod:`ethd_controller.timing_guard`). While a drive is not OPERATION ENABLED (a fault, a stop,
or before the enable), the positions and velocities are NaN: the controller refuses those
ticks (``joint state holds NaN/inf``, zero torque) and says so in its state; the drives'
states and error codes are on ``diagnostics``.

The torque applied (:mod:`ethd_drive.torque_gate`): the newest command if it is at most the
device file's ``torque_timeout`` old, each joint limited to its ``torque_limit``, zero for a
joint outside its ``joint_limits``; none on an uncalibrated device. A stale or missing command
stops the drives (quick stop, then disabled: never a held stale torque); they re-enable once
commands are fresh again. The backend (parameter ``backend``, :mod:`ethd_drive.backend`):
``canopen`` (CiA 402 drives, SYNC every ``sync_period``: the graph's clock) or
``ros2_control`` (a joint_state_broadcaster's cycle). Like the sim, the node starts the cycle
once ``joint_states`` has ``wait_subscribers`` subscribers and the nodes of ``wait_for_nodes``
are ready. Real time only.
"""

from __future__ import annotations

import math
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ethd_device.device import DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.joints import JOINT_NAMES, by_name
from ethd_drive.backend import BACKENDS, Sample, backend_class, backend_params
from ethd_drive.device_file import load_device_file
from ethd_drive.torque_gate import Decision, TorqueGate
from ethd_ros.latency import LatencyStats
from ethd_ros.node_main import LOOP_PRIORITY, run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.polled import PolledSubscription
from ethd_ros.qos import stream_qos
from ethd_ros.ready import ReadyWatcher
from ethd_ros.stamps import to_ns
from ethd_ros.throttle import Throttled
from ethd_ros.wire import M, WirePublisher, header
from ethd_sim.sim_tf import RingTf


def node_params() -> list[Param]:
    """The node's parameters, with those of every registered backend."""
    specs = [
        Param('backend', 'canopen', 'where the motors are: ' + ', '.join(BACKENDS) +
              ' (canopen: CiA 402 drives on a CAN bus; ros2_control: a '
              'joint_state_broadcaster and a forward_command_controller)',
              choices=tuple(BACKENDS), read_only=True),
        Param('device_file', '', "the device file (YAML: bus, drives, motors, calibration); "
              "empty: the bundled emulated device's", read_only=True),
        Param('wait_subscribers', 3, 'joint_states subscribers to wait for before the cycle '
              'starts (then 0.5 s more for the other matches)', lo=0, hi=100, read_only=True),
        Param('wait_for_nodes', '', 'comma-separated node names to wait for on '
              'ethd_graph/ready before the cycle starts; empty: do not wait', read_only=True),
        Param('tf_rate', 50.0, 'Hz, rate of the base -> ring transform on /tf (0: none)',
              lo=0.0, hi=1000.0, read_only=True),
    ]
    for name in BACKENDS:
        specs += backend_params(name)
    return specs


PARAMS = node_params()


class DriveNode(Node):
    """Thin adapter: a backend's cycle <-> joint_states and ethd/joint_torques."""

    def __init__(self) -> None:
        """Declare the parameters, read the device file; the backend starts from a timer."""
        super().__init__('ethd_drive')
        self.params = p = NodeParams(self, node_params())
        self.loop_priority = LOOP_PRIORITY
        self.device = load_device_file(p['device_file'] or None)
        # a ros2_control device's angles are its hardware interface's: nothing to calibrate
        calibrated = self.device.calibrated or p['backend'] == 'ros2_control'
        self.gate = TorqueGate(self.device.joints, self.device.torque_timeout, calibrated)
        if not calibrated:
            self.get_logger().warning(
                f'device file {self.device.path}: not calibrated (no offset): no torque until '
                '`ethd drive calibrate` has written the offsets')
        self.pub_js = WirePublisher(self, JointState, 'joint_states', False)
        self.sub_torque = PolledSubscription(self, JointState, 'ethd/joint_torques',
                                             stream_qos(False))
        self.pub_diag = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.tf = RingTf(self, DeviceParams().geometry, p['tf_rate'], self.device.sync_period,
                         False)
        self.graph_ready = ReadyWatcher(
            self, [n.strip() for n in p['wait_for_nodes'].split(',')])
        self.latency = LatencyStats()
        self.bad_torques = 0
        self.published = 0
        self._warn = Throttled(self.get_logger().warning, 1.0)
        self._last_reason = ''
        self.backend: Any = None
        self._start_wall = math.inf
        self._started = False
        self._wait_timer = self.create_timer(0.05, self._wait_and_start)
        self.create_timer(1.0, self._diagnostics)

    # --- start --------------------------------------------------------------------------------
    def _wait_and_start(self) -> None:
        if self.backend is None:  # connect first: a missing drive fails at once
            self.backend = backend_class(self.params['backend'])(
                self, self.params, self.device, self)
            return
        if self._start_wall == math.inf:
            need = self.params['wait_subscribers']
            if (self.pub_js.get_subscription_count() < need
                    or self.sub_torque.get_publisher_count() < 1 or not self.graph_ready.ready):
                self.get_logger().info(
                    f'waiting for the graph: joint_states has '
                    f'{self.pub_js.get_subscription_count()}/{need} subscribers, '
                    f'{self.sub_torque.get_publisher_count()} torque publisher(s), not ready '
                    f"yet: {', '.join(self.graph_ready.missing()) or 'none'}",
                    throttle_duration_sec=5.0)
                return
            self._start_wall = time.monotonic() + 0.5
            return
        if time.monotonic() < self._start_wall:
            return
        self._wait_timer.cancel()
        self.gate.start(time.monotonic())
        self.backend.start()
        self._started = True
        self.get_logger().info('graph connected: drives enabled, cycle started')

    # --- the backend's hooks (its thread) -----------------------------------------------------
    def decide(self, q: tuple[float, float]) -> Decision:
        """Take the commands that came; the set-points of this cycle."""
        for data, info in self.sub_torque.take_with_info():
            try:
                msg = self.sub_torque.decode(data)
            except Exception:  # noqa: BLE001 - rosbags raises several types for bad CDR
                msg = None
            tau = self._torque_of(msg) if msg is not None else None
            if msg is None:
                self.bad_torques += 1
                self._warn('ignoring an undecodable torque command; zero torque applied')
            received = int(info['received_timestamp'])
            self.gate.take(tau, time.monotonic() - (time.time_ns() - received) * 1e-9)
            if msg is not None:
                self.latency.add((received - to_ns(msg.header.stamp)) * 1e-9)
        dec = self.gate.decide(time.monotonic(), q)
        if dec.reason and dec.reason != self._last_reason:
            self._warn(f'torque: {dec.reason}')
        self._last_reason = dec.reason
        return dec

    def take(self, msg: Any) -> None:
        """A torque command that came by a subscription of the backend's (now)."""
        self.gate.take(self._torque_of(msg), time.monotonic())
        self.latency.add((time.time_ns() - to_ns(msg.header.stamp)) * 1e-9)

    def _torque_of(self, msg: Any) -> tuple[float, float] | None:
        joints = by_name(msg.name, (), (), msg.effort)
        eff = joints.effort
        if joints.reason or not all(math.isfinite(e) for e in eff):
            self.bad_torques += 1
            self._warn(f'ignoring torque command ({joints.reason or f"effort {list(eff)}"}); '
                       'zero torque applied')
            return None
        return (float(eff[0]), float(eff[1]))

    def publish(self, s: Sample) -> None:
        """One cycle's joint state (and the ring's transform when due)."""
        js = M.JointState(header=header(s.stamp_ns, 'base'), name=list(JOINT_NAMES),
                          position=np.array(s.position, float),
                          velocity=np.array(s.velocity, float),
                          effort=np.array(s.effort, float))
        try:
            self.pub_js.publish(js)
            if all(map(math.isfinite, s.position)):
                self.tf.maybe_publish(self.published, s.stamp_ns, s.position)
        except Exception:  # the context went down under a publish: a stop, not a failure
            if self.context.ok():
                raise
        self.published += 1

    # --- report and stop ----------------------------------------------------------------------
    def _diagnostics(self) -> None:
        if self.backend is None:
            return
        values = dict(self.backend.status())
        w = self.latency.window()
        values.update({'torque_latency_p50_ms': f"{w['p50_ms']:.3f}",
                       'torque_latency_p99_ms': f"{w['p99_ms']:.3f}",
                       'bad_torques': str(self.bad_torques),
                       'published': str(self.published),
                       'calibrated': str(self.device.calibrated).lower()})
        stopped = values.get('stopped', 'no') != 'no'
        level = DiagnosticStatus.ERROR if stopped else DiagnosticStatus.OK
        status = DiagnosticStatus(
            level=level, name=f'{self.get_fully_qualified_name()}: drives',
            hardware_id=f'{self.params["backend"]} {self.device.interface} '
                        f'{self.device.channel}',
            message=f"stopped: {values['stopped']}" if stopped else 'running',
            values=[KeyValue(key=k, value=v) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(msg)

    def close(self) -> None:
        """Quick stop and disable the drives, release the bus."""
        if self.backend is not None:
            self.backend.close()
        self.sub_torque.destroy()


def main(args: list[str] | None = None) -> None:
    """Run the drive node."""
    def build() -> DriveNode:
        try:
            return DriveNode()
        except ConfigError as exc:
            raise ConfigError(f'ethd_drive: {exc}') from None
    run_node(build, args)
