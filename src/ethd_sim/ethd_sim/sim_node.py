"""
The /ethd_sim node: stands in for the motors, the encoders and the operator's finger.

Subscribes ``ethd/joint_torques`` (sensor_msgs/JointState, effort = [tau1, tau2] N.m).
Publishes ``joint_states`` (quantised encoder positions, the drive's velocity estimate, the
applied efforts), ``ethd/finger_truth`` (ground truth) and, in lockstep, ``/clock`` (relative
names but ``/clock``: ``/joint_states``, ``/ethd/...`` in the root namespace).

Timing (parameter ``timing``): ``realtime`` integrates one control period per wall-clock
period with the latest torque (zero if it is older than ``torque_timeout``: the drive's
watchdog), from a thread of its own that sleeps to absolute deadlines (the motor driver's clock
on a real device: it paces the whole chain); ``lockstep`` publishes step k, then waits for the
torque stamped with step k before it integrates and publishes step k+1 (it re-sends step k
after ``lockstep_retry`` s of silence). The scenario's ``delay`` keys delay the torque applied
and the joint states published, alike in both (:mod:`ethd_sim.transport_delay`).

Interactive (``scenario`` empty, the default: the bundled ``interactive`` scenario, the paper's
wall; or ``interactive:=true`` with any scenario): the operator's finger target comes from
``ethd/operator_target`` and ``/clicked_point`` (``geometry_msgs/PointStamped``, base frame; see
:mod:`ethd_sim.sim_target_input`), moved there by :class:`ethd_sim.finger_target.TargetFollower`
(at most 0.45 m/s and 10 m/s^2), and the sim runs until stopped. A scenario with ``loop: true``
replays its trajectory every ``duration`` s until stopped. Both timings work in both.

Also publishes the ``base`` -> ``ring`` transform on ``/tf`` at ``tf_rate``
(:mod:`ethd_sim.sim_tf`).
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import numpy as np
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from ethd_device.device import DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.joints import JOINT_NAMES, by_name
from ethd_msgs.msg import FingerTruth
from ethd_ros.latency import LatencyStats
from ethd_ros.node_main import LOOP_PRIORITY, run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.polled import PolledSubscription
from ethd_ros.qos import clock_qos, stream_qos
from ethd_ros.ready import ReadyWatcher
from ethd_ros.stamps import from_ns, step_stamp, to_ns
from ethd_ros.throttle import Throttled
from ethd_ros.wire import M, WirePublisher, header, point, subscribe, vec
from ethd_sim.finger_target import LiveTrajectory, TargetFollower
from ethd_sim.physics import Physics, SimOutput
from ethd_sim.scenario import load_scenario
from ethd_sim.sim_target_input import TargetInput
from ethd_sim.sim_tf import RingTf
from ethd_sim.trajectory import LoopedTrajectory
from ethd_sim.transport_delay import sensing_link, torque_link

#: The scenario of ``scenario:=''``: the paper's wall, the target from a topic.
INTERACTIVE = 'interactive'

PARAMS = [
    Param('scenario', '', 'Scenario to play: a bundled name (fig09_switch, ...) or the path of '
          "a scenario YAML file; empty: interactive on the paper's wall (the bundled "
          "'interactive' scenario)", read_only=True),
    Param('interactive', False, 'The finger target comes from ethd/operator_target and '
          '/clicked_point (PointStamped, base frame) instead of the trajectory, and the sim runs '
          'until stopped (always so with an empty scenario)', read_only=True),
    Param('tf_rate', 50.0, 'Hz, rate of the base -> ring transform on /tf (0: none)', lo=0.0,
          hi=1000.0, read_only=True),
    Param('timing', 'realtime', 'realtime: wall clock, latest torque; lockstep: publish /clock '
          "and wait for each step's torque", choices=('realtime', 'lockstep'), read_only=True),
    Param('torque_timeout', 0.05, 's, realtime: a torque command older than this is replaced '
          'by zero (drive watchdog)', lo=0.001, hi=10.0),
    Param('wait_subscribers', 3, '/joint_states subscribers to wait for before step 0 (then '
          '0.5 s more for the other matches)', lo=0, hi=100, read_only=True),
    Param('wait_for_nodes', '', 'comma-separated node names to wait for on ethd_graph/ready '
          '(each announces itself once its inputs are matched) before step 0, e.g. '
          "'ethd_estimator,ethd_controller'; empty: do not wait", read_only=True),
    Param('lockstep_retry', 1.0, 's, lockstep: re-send the current step when its torque has '
          'not come for this long', lo=0.01, hi=60.0),
    Param('exit_when_done', False, 'Stop the node when the scenario duration has been played'),
]


class SimNode(Node):
    """Thin adapter around :class:`ethd_sim.physics.Physics`."""

    def __init__(self) -> None:
        """Declare parameters, load the scenario, start the loop."""
        super().__init__('ethd_sim')
        self.params = NodeParams(self, PARAMS)
        self.scn = load_scenario(self.params['scenario'] or INTERACTIVE)
        self.lockstep = self.params['timing'] == 'lockstep'
        # real time: the haptic loop's process asks for SCHED_FIFO (ethd_ros.node_main)
        self.loop_priority = 0 if self.lockstep else LOOP_PRIORITY
        self.dt = self.scn.physics.dt
        self.interactive = self.params['interactive'] or not self.params['scenario']
        traj = self.scn.trajectory
        self.target: TargetInput | None = None
        if self.interactive:
            x0, y0, _, _ = traj.at(0.0)
            try:
                follower = TargetFollower(x0, y0)
            except ValueError as exc:
                raise ConfigError(f"scenario '{self.scn.name}': {exc}") from None
            traj = LiveTrajectory(follower, self.dt / self.scn.physics.substeps)
            self.target = TargetInput(self, follower)
        elif self.scn.loop:
            traj = LoopedTrajectory(traj, self.scn.duration)
        device = DeviceParams()
        self.phys = Physics(device, self.scn.finger, self.scn.physics, traj)
        endless = self.interactive or self.scn.loop
        self.n_steps = math.inf if endless else int(round(self.scn.duration / self.dt)) + 1
        self.k = 0
        self.out: SimOutput = self.phys.output()
        self.drive = torque_link(self.scn.delay, self.dt, self.scn.seed)  # the scenario's delay
        self.sensed = sensing_link(self.scn.delay, self.dt, self.out)
        self.done = False
        self.bad_torques = 0
        self._warn_torque = Throttled(self.get_logger().warning, 1.0)
        self.retries = 0
        self.overruns = 0
        qos = stream_qos(self.lockstep)
        self.pub_js = WirePublisher(self, JointState, 'joint_states', self.lockstep)
        self.pub_truth = WirePublisher(self, FingerTruth, 'ethd/finger_truth', self.lockstep)
        self.pub_clock = (self.create_publisher(Clock, '/clock', clock_qos())
                          if self.lockstep else None)
        self.tf = RingTf(self, device.geometry, self.params['tf_rate'], self.dt, self.lockstep)
        # lockstep: each torque advances the step; real time: the loop takes the newest one at
        # each deadline (no callback per command)
        self.sub_torque: Any = (
            subscribe(self, JointState, 'ethd/joint_torques', self._on_torque, qos, local=False)
            if self.lockstep else PolledSubscription(self, JointState, 'ethd/joint_torques', qos))
        self._torque = (0.0, 0.0)
        self._torque_received = -math.inf  # ns, system clock: when DDS received it
        self._sent_wall = 0.0
        self._started = False
        self._start_wall = math.inf
        self.graph_ready = ReadyWatcher(
            self, [n.strip() for n in self.params['wait_for_nodes'].split(',')])
        self._wait_timer = self.create_timer(0.05, self._wait_and_start)
        self._loop: threading.Thread | None = None
        self.latency = LatencyStats()  # real time: sample stamp -> torque arrival
        if not self.lockstep:
            self.pub_diag = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
            self.create_timer(1.0, self._diagnostics)
        how = ('interactive: finger target from ethd/operator_target and /clicked_point, '
               'until stopped' if self.interactive else
               'looped until stopped' if self.scn.loop else f'{self.scn.duration:g} s')
        self.get_logger().info(
            f"scenario '{self.scn.name}' ({how}), timing {self.params['timing']}")

    # --- commands -----------------------------------------------------------------------------
    def _torque_of(self, msg: Any) -> tuple[float, float] | None:
        joints = by_name(msg.name, (), (), msg.effort)
        if joints.reason:
            self.bad_torques += 1
            self._warn_torque(f'ignoring torque command: {joints.reason}; zero torque applied')
            return None
        eff = list(joints.effort)
        if not all(math.isfinite(e) for e in eff):
            self.bad_torques += 1
            self._warn_torque(
                f'ignoring malformed torque command (effort={eff}): expected finite values; '
                'zero torque applied')
            return None
        return (float(eff[0]), float(eff[1]))

    def _take_torques(self) -> None:
        """
        Real time: take the torque commands that came since the last step; the newest holds.

        The latency of each is from its stamp (the sample it was computed from) to its
        reception by DDS (both on the system clock).
        """
        for data, info in self.sub_torque.take_with_info():
            try:
                msg = self.sub_torque.decode(data)
            except Exception:  # noqa: BLE001 - rosbags raises several types for bad CDR
                self.bad_torques += 1
                self._warn_torque('ignoring an undecodable torque command; zero torque applied')
                msg = None
            tau = self._torque_of(msg) if msg is not None else None
            received = int(info['received_timestamp'])
            self._torque = tau or (0.0, 0.0)
            self._torque_received = received
            if msg is not None:
                self.latency.add((received - to_ns(msg.header.stamp)) * 1e-9)

    def _on_torque(self, msg: Any) -> None:
        """Lockstep: the torque of the current step advances the sim."""
        tau = self._torque_of(msg)
        if self.done or not self._started:
            return
        if to_ns(msg.header.stamp) != step_stamp(self.k, self.dt):
            return  # a re-sent torque of an earlier step
        self._advance(self.drive.step(self.k, tau or (0.0, 0.0)))
        if not self.done:
            self._publish()

    # --- start and lockstep -------------------------------------------------------------------
    def _wait_and_start(self) -> None:
        """Start once the graph is connected; in lockstep, re-send a step that got no torque."""
        if self._start_wall == math.inf:
            need = self.params['wait_subscribers']
            if (self.pub_js.get_subscription_count() < need
                    or self.pub_truth.get_subscription_count() < 1
                    or self.sub_torque.get_publisher_count() < 1
                    or not self.graph_ready.ready):
                self.get_logger().info(
                    f'waiting for the graph: joint_states has '
                    f'{self.pub_js.get_subscription_count()}/{need} subscribers, '
                    f'{self.sub_torque.get_publisher_count()} torque publisher(s), '

                    f"not ready yet: {', '.join(self.graph_ready.missing()) or 'none'}",
                    throttle_duration_sec=5.0)
                return
            self._start_wall = time.monotonic() + 0.5  # let the other matches settle
            return
        if not self._started:
            if time.monotonic() < self._start_wall:
                return
            self._started = True
            self.get_logger().info('graph connected: starting')
            if self.lockstep:
                self._publish()
            else:  # step 0 and the rest from the loop's thread, on its deadlines
                self._loop = threading.Thread(target=self._realtime_loop, name='ethd_sim_loop',
                                              daemon=True)
                self._loop.start()
            return
        silent = time.monotonic() - self._sent_wall
        if self.lockstep and not self.done and silent > self.params['lockstep_retry']:
            self.retries += 1
            self.get_logger().warning(f'no torque for step {self.k} after '
                                      f"{self.params['lockstep_retry']} s: re-sending it",
                                      throttle_duration_sec=5.0)
            self._publish()

    # --- realtime -----------------------------------------------------------------------------
    def _realtime_loop(self) -> None:
        """One step per period, at absolute deadlines; late by > 10 periods: the time is lost."""
        deadline = time.monotonic()
        try:
            self._publish()
            while not self.done and self.context.ok():
                deadline += self.dt
                delay = deadline - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                elif delay < -10 * self.dt:
                    lost = int(-delay / self.dt)
                    self.overruns += lost
                    deadline += lost * self.dt
                self._take_torques()
                fresh = (time.time_ns() - self._torque_received) * 1e-9 <= \
                    self.params['torque_timeout']
                self._advance(self.drive.step(self.k, self._torque if fresh else (0.0, 0.0)))
                if not self.done:
                    self._publish()
        except Exception:  # the context went down under a publish: a stop, not a failure
            if self.context.ok():
                raise

    def close(self) -> None:
        """Stop the real-time loop before the node goes."""
        self.done = True
        if self._loop is not None:
            self._loop.join(timeout=1.0)
        if isinstance(self.sub_torque, PolledSubscription) and not (
                self._loop is not None and self._loop.is_alive()):
            self.sub_torque.destroy()

    # --- shared -------------------------------------------------------------------------------
    def _advance(self, tau: tuple[float, float]) -> None:
        self.out = self.phys.step(tau)
        self.k += 1
        if self.k >= self.n_steps:
            self._finish()

    def _finish(self) -> None:
        self.done = True
        self.get_logger().info(f"scenario '{self.scn.name}' done after {self.k} steps "
                               f'({self.retries} re-sent, {self.bad_torques} bad torques)')
        if not self.lockstep:
            s = self.latency.overall()
            self.get_logger().info(
                f"torque latency over the run: n {s['n']}, p50 {s['p50_ms']:.2f} ms, p99 "
                f"{s['p99_ms']:.2f} ms, max {s['max_ms']:.2f} ms; {self.overruns} periods lost")
        if self.params['exit_when_done']:
            self.context.try_shutdown()

    def _diagnostics(self) -> None:
        """Once a second on ``diagnostics``: the loop's torque latency and lost periods."""
        if not self._started or self.done:
            return
        w = self.latency.window()
        level = DiagnosticStatus.OK if w['n'] and w['p99_ms'] < 2.0 else DiagnosticStatus.WARN
        values = {**{k: f'{v:.3f}' if isinstance(v, float) else str(v) for k, v in w.items()},
                  'periods_lost': str(self.overruns), 'bad_torques': str(self.bad_torques)}
        status = DiagnosticStatus(
            level=level, name=f'{self.get_fully_qualified_name()}: loop', hardware_id='ethd_sim',
            message=f"torque latency p99 {w['p99_ms']:.2f} ms over the last second",
            values=[KeyValue(key=k, value=v) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(msg)

    def _publish(self) -> None:
        o = self.out
        ns = step_stamp(self.k, self.dt) if self.lockstep else self.get_clock().now().nanoseconds
        if self.pub_clock is not None:
            self.pub_clock.publish(Clock(clock=from_ns(ns)))
        hdr = header(ns, 'base')
        s = self.sensed.step(self.k, o)  # the joint state of step k - the sensing delay
        js = M.JointState(header=hdr, name=list(JOINT_NAMES), position=np.array(s.q_meas, float),
                          velocity=np.array(s.dq_meas, float), effort=np.array(s.effort, float))
        truth = M.FingerTruth(
            header=hdr, seq=self.k, position=point(*o.finger), velocity=vec(*o.finger_vel),
            radius=float(self.scn.finger.radius), contact_force=vec(*o.contact_force),
            position_ring=point(o.finger[0] - o.ring[0], o.finger[1] - o.ring[1]),
            ring_position=point(*o.ring), reference=point(*o.reference))
        self.pub_truth.publish(truth)
        self.pub_js.publish(js)
        self.tf.maybe_publish(self.k, ns, o.q_meas)
        self._sent_wall = time.monotonic()


def main(args: list[str] | None = None) -> None:
    """Run the sim node."""
    def build() -> SimNode:
        try:
            return SimNode()
        except ConfigError as exc:
            raise ConfigError(f'ethd_sim: {exc}') from None
    run_node(build, args)
