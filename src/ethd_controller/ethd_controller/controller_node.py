"""
The /ethd_controller node: the switch or the smooth law at the control rate, on a local world.

Subscribes ``joint_states`` (1 kHz: each one is a tick), ``ethd/finger`` (the estimator's
Kalman state, once per scan) and ``ethd/contact`` (the virtual environment's local model of
the scene, once per finger state); publishes ``ethd/joint_torques`` (sensor_msgs/JointState,
effort = saturated torques, N.m) and ``ethd/controller_state`` once per tick (relative names:
``/joint_states``, ``/ethd/...`` in the root namespace). Only the sim and the controller
exchange messages at 1 kHz: at each tick the controller extrapolates the newest finger state
to the tick and evaluates the newest local model there (:mod:`ethd_controller.local_world`;
which state and model step k uses: :mod:`ethd_device.step_inputs`), with the R_f in use and
the radius estimate (:mod:`ethd_controller.radius_estimate`) and the passivity observer's
port power, energy and verdict (:mod:`ethd_controller.passivity`). ``control_mode`` (switch |
smooth) and every gain can be changed at run time (``ros2 param set`` / ``ethd param set``); a
change takes effect at the next tick, atomically, and is logged. Inputs older than
``stale_timeout`` (or a proximity measurement older than ``measurement_timeout``), missing,
or holding NaN/inf give zero torque with the reason in the state; the law resumes by itself
when fresh data returns.

Real time: a tick runs as soon as its joint state comes, with the newest finger state and
model that have come. The joint state and the proximity measurement count as old as the
longer of their stamp's age and the time since they arrived (wall clock): a sender whose clock
is ahead cannot make old data look fresh. The finger state and the model are stale when they
stop coming (``stale_timeout`` since the last one arrived); how old the finger's data is, is
the measurement age's (``measurement_timeout``).
Lockstep: tick k waits for the finger state stamped k when a scan is delivered at k, and for
the model stamped k - 1 when one was made then (:mod:`ethd_ros.ticks`), at most
``lockstep_timeout`` s of wall time. Outputs carry the stamp of the step's joint state. A stamp
more than 1 ms in the future, or a negative measurement age, is refused (zero torque,
STATUS_INVALID).
"""

from __future__ import annotations

from dataclasses import fields, replace
import math
import time
from typing import Any

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ethd_controller.control_law import law_names
from ethd_controller.controller import (
    AGE_EPSILON,
    DERIVATIVES,
    FINGER_RADIUS_RANGE,
    MODES,
    PASSIVITY_DAMPING_RANGE,
    RADIUS_RESIDUAL_RANGE,
    RING_RADIUS_RANGE,
    SKEW_TOLERANCE,
    STATUS_INVALID,
    STATUS_OK,
    TORQUE_MAX,
    TRACKING_FRAMES,
    ControlInputs,
    Controller,
    ControllerParams,
    ControlOutput,
)
from ethd_controller.force_bound import FORCE_LIMIT_RANGE
from ethd_controller.local_world import LocalWorld, WorldAt, control_inputs
from ethd_controller.radius_estimate import RADIUS_SOURCES
from ethd_device.device import CONTROL_RATE, SENSOR_RATE, DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.five_bar import fk_jacobian
from ethd_device.joints import JOINT_NAMES, by_name
from ethd_device.ring_sensors import latency_ticks
from ethd_device.step_inputs import MODEL_DELAY_STEPS, finger_due, model_due
from ethd_estimator.estimator import FingerSnapshot
from ethd_msgs.msg import ContactState, ControllerState, FingerState
from ethd_ros.node_main import LOOP_PRIORITY, run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.qos import stream_qos
from ethd_ros.ready import ReadyAnnouncer
from ethd_ros.stamps import to_ns
from ethd_ros.throttle import Throttled
from ethd_ros.tick_gate import Tick
from ethd_ros.ticks import TRIGGER, TRIGGER_TOPIC, TickInputs, arrival_ages, timing_params
from ethd_ros.wire import M, WirePublisher, header, point, subscribe, vec
from ethd_virtual_env.local_model import LocalModel, model_from_wire

#: s between two counts of the inputs' publishers
PUBLISHER_CHECK_PERIOD = 0.5
_EMPTY = np.zeros(0)
D = ControllerParams()

PARAMS = [
    Param('control_mode', D.mode, 'switch: PD tracking switched off by the force display (eqs '
          '1-8); smooth: tracking faded by beta, force from the ring avatar (eqs 9-10)',
          choices=MODES),
    Param('k_t', list(D.k_t), 'N.m/rad, tracking stiffness K_t (joint 1, joint 2)', lo=0.0,
          hi=1000.0, length=2),
    Param('b_t', list(D.b_t), 'N.m.s/rad, tracking damping B_t', lo=0.0, hi=100.0, length=2),
    Param('k_e', list(D.k_e), 'N/m, virtual-wall stiffness K_e (x, y)', lo=0.0, hi=1e5,
          length=2),
    Param('b_e', list(D.b_e), 'N.s/m, virtual-wall damping B_e (x, y)', lo=0.0, hi=1e3,
          length=2),
    Param('alpha', D.alpha, '1/N, sharpness of the switch S = exp(-alpha |F_e|) (eq 3)',
          lo=1e-6, hi=1e6),
    Param('ring_radius', D.ring_radius, "m, R_r: inner radius of the ring (+-50 % of the "
          "device's)", lo=RING_RADIUS_RANGE[0], hi=RING_RADIUS_RANGE[1]),
    Param('finger_radius', D.finger_radius, 'm, R_f: finger radius the switch law assumes',
          lo=FINGER_RADIUS_RANGE[0], hi=FINGER_RADIUS_RANGE[1]),
    Param('finger_radius_max', D.finger_radius_max, 'm, R_f,max of the smooth law (eq 9)',
          lo=FINGER_RADIUS_RANGE[0], hi=FINGER_RADIUS_RANGE[1]),
    Param('beta_floor', D.beta_floor, 'floor of beta (eq 9), dimensionless', lo=1e-6, hi=1.0),
    Param('torque_limit', D.torque_limit, "N.m, saturation of each joint torque (at most the "
          "device's peak)", lo=0.0, hi=TORQUE_MAX),
    Param('dx_filter_hz', D.dx_filter_hz, 'Hz, cut-off of the filtered difference of Delta X',
          lo=0.1, hi=10000.0),
    Param('ring_vel_filter_hz', D.ring_vel_filter_hz, "Hz, cut-off of the ring's velocity "
          'estimate V_r (eq 10: d_r-dot = -n_r . V_r)', lo=0.1, hi=10000.0),
    Param('velocity_deadband', D.velocity_deadband, 'rad, encoder deadband of the ring velocity '
          'estimate (a little over half a count: no limit cycle from a flipping count; 0: none)',
          lo=0.0, hi=0.01),
    Param('stale_timeout', D.stale_timeout, 's, joint state / finger / contact older than '
          'this: zero torque', lo=1e-4, hi=10.0),
    Param('measurement_timeout', D.measurement_timeout, 's, last proximity measurement older '
          'than this: zero torque', lo=1e-4, hi=10.0),
    Param('timing_margin', D.timing_margin, 'fraction of the smallest delay margin of the '
          "loops (tracking per joint, the wall; from the gains and the device's inertias) the "
          'averaged loop delay may use before zero torque (STATUS_TIMING)', lo=0.05, hi=4.0),
    Param('timing_window', D.timing_window, 's, averaging time of the tick period and input '
          'latency the timing guard watches', lo=0.005, hi=10.0),
    Param('timing_recover', D.timing_recover, 's the averaged loop delay must stay below 80 % '
          'of its bound before torque comes back', lo=0.0, hi=60.0),
    Param('torque_ramp', D.torque_ramp, 's, torque ramp after a timing fallback (no jump)',
          lo=0.0, hi=10.0),
    Param('tracking_frame', D.tracking_frame, 'eq (5): base: eps_X = X_f/0 (estimate) - X_r/0 '
          '(encoders); relative: eps_X = X_f/r, the finger relative to the ring from the ring '
          "sensors (the estimator's position_ring), as the paper writes it",
          choices=TRACKING_FRAMES),
    Param('derivative', D.derivative, "the s of eqs (2) and (6): estimate: the Kalman "
          "filter's velocity (eps_X-dot = V_f - J q-dot - dX-dot, d_f-dot = -n . V_f); "
          'difference: eps_X and the finger estimate differenced tick to tick, low-passed at '
          'derivative_filter_hz', choices=DERIVATIVES),
    Param('derivative_filter_hz', D.derivative_filter_hz, 'Hz, cut-off of the low-pass on '
          'those differences (derivative difference)', lo=0.1, hi=10000.0),
    Param('finger_radius_source', D.finger_radius_source, "the switch law's R_f: fixed: "
          'finger_radius; estimated: the gated, filtered circle-fit radius of ethd/finger, '
          'handed over once confident, frozen while the finger is against the ring, '
          'finger_radius until then', choices=RADIUS_SOURCES),
    Param('radius_min_sensors', D.radius_min_sensors, 'fewest sensors in the circle fit for a '
          'radius sample to pass the gate', lo=3, hi=64),
    Param('radius_max_residual', D.radius_max_residual, 'm, largest RMS residual of the fit '
          'for a radius sample to pass the gate', lo=RADIUS_RESIDUAL_RANGE[0],
          hi=RADIUS_RESIDUAL_RANGE[1]),
    Param('radius_filter_tau', D.radius_filter_tau, 's, time constant of the low-pass of the '
          'accepted radius samples', lo=1e-4, hi=10.0),
    Param('radius_confidence', D.radius_confidence, 'confidence (share of recent samples that '
          'passed the gate) needed to hand R_f over to the estimate', lo=1e-3, hi=1.0),
    Param('passivity_control', D.passivity_control, 'Hannaford-Ryu passivity controller on the '
          "device port (a bool): when the observer's episode energy is negative, damp V_r with "
          'alpha = -E / (dt V_r . V_r), at most passivity_damping_max'),
    Param('passivity_damping_max', D.passivity_damping_max, "N.s/m, the passivity "
          "controller's damping limit", lo=PASSIVITY_DAMPING_RANGE[0],
          hi=PASSIVITY_DAMPING_RANGE[1]),
    Param('force_limit', D.force_limit, 'N, the largest force the device puts on the ring '
          '(|J^-T tau|, whatever the law asks: the torque is scaled down, direction kept, and '
          'the state says saturated)', lo=FORCE_LIMIT_RANGE[0], hi=FORCE_LIMIT_RANGE[1]),
    Param('gain_schedule_max', D.gain_schedule_max, 'past the timing bound by a factor r up to '
          'this, every loop runs with K / r^2 and B / r (the delay margin r times larger); '
          'beyond it, zero torque (1: no schedule)', lo=1.0, hi=10.0),
    Param('gain_ramp', D.gain_ramp, 's, a gain set at run time (k_t, b_t, k_e, b_e, '
          'beta_floor) comes in linearly over this (0: at once)', lo=0.0, hi=10.0),
    Param('rate', float(CONTROL_RATE), "Hz, control rate (the sim's step rate: sets the "
          'period of the filtered differences)', lo=1.0, hi=100000.0, read_only=True),
    Param('sensor_rate', float(SENSOR_RATE), 'Hz, scan rate of the ring driver (lockstep: '
          'the steps that wait for a finger state)', lo=1.0, hi=5000.0, read_only=True),
    Param('sensor_latency', 0.0, "s from a scan's sampling to its delivery (lockstep: the "
          "ring driver's latency)", lo=0.0, hi=0.1, read_only=True),
    *timing_params('the finger state and the scene model it uses'),
]
_FIELDS = {f.name for f in fields(ControllerParams)}


def controller_params(values: dict[str, Any]) -> ControllerParams:
    """The core's parameters from the node's; raises ConfigError naming a bad value."""
    kw = {k: (tuple(v) if isinstance(v, list) else v) for k, v in values.items()
          if k in _FIELDS}
    return ControllerParams(mode=values['control_mode'], dt=1.0 / values['rate'],
                            **kw).validated()


FRAMES = {FingerState.FRAME_BASE: 'base', FingerState.FRAME_RING: 'ring'}


def snapshot(fs: Any) -> FingerSnapshot:
    """The estimator's state of a FingerState message (rosbags or rclpy object)."""
    stamp = to_ns(fs.header.stamp) * 1e-9
    ring = FRAMES.get(int(getattr(fs, 'frame', 0)), 'base') == 'ring'
    pos = fs.position_ring if ring else fs.position_base
    vel = fs.velocity_ring if ring else fs.velocity
    age = float(fs.measurement_age)
    return FingerSnapshot(
        stamp, bool(fs.valid), 'ring' if ring else 'base', float(pos.x), float(pos.y),
        float(vel.x), float(vel.y), float(fs.position_ring.x), float(fs.position_ring.y),
        float(fs.radius), int(fs.sensors_used), float(fs.fit_residual),
        stamp - age if age >= -AGE_EPSILON else stamp + 1.0,  # negative: refused as such
        (float(fs.ring_position.x), float(fs.ring_position.y)))


def local_model(cs: Any, last: LocalModel | None = None) -> LocalModel:
    """
    The local model of a ContactState message.

    :param last: the model in use: when the new one holds the same objects (the scene has not
        changed near the finger), its scene is reused, not decoded again.
    :raises ConfigError: an object of an unknown type, values that do not fit it, non-finite
        numbers.
    """
    objects = [(str(o.id), str(o.type), [float(v) for v in o.values]) for o in cs.objects]
    try:
        model = model_from_wire(
            to_ns(cs.header.stamp) * 1e-9, objects, float(cs.blend_radius), float(cs.reach),
            int(cs.scene_version), float(cs.ramp_scale), float(cs.ramp_rate),
            float(cs.finger_radius), float(cs.ring_radius), last)
    except KeyError as exc:
        raise ConfigError(f'local model: unknown shape type {exc}') from None
    for v in (model.reach, model.ramp_scale, model.ramp_rate, model.finger_radius,
              model.ring_radius):
        if not math.isfinite(v):
            raise ConfigError('local model: reach, ramp and radii must be finite')
    return model


class ControllerNode(Node):
    """Thin adapter around :class:`ethd_controller.controller.Controller`."""

    def __init__(self) -> None:
        """Declare parameters, subscribe, start the tick source."""
        super().__init__('ethd_controller')
        # the laws registered by now (a plug-in may have added one since import)
        specs = [replace(s, choices=law_names()) if s.name == 'control_mode' else s
                 for s in PARAMS]
        self.params = p = NodeParams(self, specs, validate=controller_params,
                                     apply=self._apply)
        self.ctl = Controller(controller_params(p.values))
        self.geometry = DeviceParams().geometry
        self.lockstep = p['timing'] == 'lockstep'
        # real time: the haptic loop's process asks for SCHED_FIFO (ethd_ros.node_main)
        self.loop_priority = 0 if self.lockstep else LOOP_PRIORITY
        self.world = LocalWorld()
        # wall-clock arrival of the finger state and of the model in use (real time)
        self._arrived: dict[str, float] = {}
        self.pub_tau = WirePublisher(self, JointState, 'ethd/joint_torques', self.lockstep)
        self.pub_state = WirePublisher(self, ControllerState, 'ethd/controller_state',
                                       self.lockstep)
        self._lag = latency_ticks(p['sensor_latency'], p['rate'])
        if self.lockstep:
            step_ns = int(round(1e9 / p['rate']))
            self.ticks = TickInputs(
                self, p, self._on_tick, {'finger': (FingerState, 'ethd/finger'),
                                         'contact': (ContactState, 'ethd/contact')},
                self._required, {'contact': MODEL_DELAY_STEPS * step_ns})
        else:
            self.ticks = TickInputs(self, p, self._on_tick)
            qos = stream_qos(False)
            subscribe(self, FingerState, 'ethd/finger', self._on_finger, qos)
            subscribe(self, ContactState, 'ethd/contact', self._on_contact, qos)
        self.announcer = ReadyAnnouncer(self, lambda: list(self.subscriptions))
        self.seq = 0
        self._was_ok = True
        self._last_tick_ns: int | None = None
        self._warn = Throttled(self.get_logger().warning, 1.0)
        self._warn_input = Throttled(self.get_logger().warning, 1.0)
        self._finger_msg: Any = None
        self._contact_msg: Any = None
        self._lost: set[str] = set()  # lockstep: inputs whose due message never came
        # a second publisher on an input (a second graph, a bag player) would mix two streams
        self._inputs = (TRIGGER_TOPIC, 'ethd/finger', 'ethd/contact')
        self._mixed = ''
        self._regressions = 0       # real time: finger states / models older than the one in use
        self._seen_regressions = 0  # both counts at the last publisher check
        self._silent_extra = ''
        self.create_timer(PUBLISHER_CHECK_PERIOD, self._check_publishers)
        self.get_logger().info(f"control_mode {self.ctl.mode}, timing {p['timing']}")

    def _apply(self, values: dict[str, Any], changed: set[str]) -> None:
        old = self.ctl.mode
        new = controller_params(values)
        self.ctl.set_params(**{f.name: getattr(new, f.name) for f in fields(new)})
        if self.ctl.mode != old:
            self.get_logger().info(f'control_mode: {old} -> {self.ctl.mode} (from the next '
                                   'tick)')

    def _required(self, stamp: int) -> frozenset[str]:
        p = self.params
        k = int(round(stamp * p['rate'] / 1e9))
        need = set()
        if finger_due(k, p['rate'], p['sensor_rate'], self._lag):
            need.add('finger')
        if model_due(k, p['rate'], p['sensor_rate'], self._lag):
            need.add('contact')
        return frozenset(need)

    def _check_publishers(self) -> None:
        """
        Hold zero torque while an input has two sources (a second graph, a bag player).

        Lockstep: any second publisher holds it. Real time: a second publisher holds it only
        while the inputs show it, stamps going back (two interleaved streams); a silent one,
        the ghost a killed node leaves in the graph until its lease runs out, is logged and
        control goes on: a restarted node is picked up at once.
        """
        many = [(t, n) for t in self._inputs if (n := self.count_publishers(t)) > 1]
        names = ', '.join(f'{self.resolve_topic_name(t)} ({n})' for t, n in many)
        regressions = self._regressions + self.ticks.regressions
        interleaved = regressions > self._seen_regressions
        self._seen_regressions = regressions
        if many and not self.lockstep and not interleaved:
            if names != self._silent_extra:
                self.get_logger().warning(
                    f'more than one publisher on {names}, the inputs in order: a restarted '
                    "node's ghost until its lease ends? Control goes on")
            self._silent_extra = names
            many = []
        elif not many:
            self._silent_extra = ''
        mixed = ('more than one publisher on ' + names + ': a second graph or a bag player on '
                 'this ROS domain? Inputs of two sources would mix') if many else ''
        if mixed and not self._mixed:
            self.get_logger().error(f'zero torque: {mixed}')
        elif self._mixed and not mixed:
            self.get_logger().info('one publisher per input again')
        self._mixed = mixed

    # --- the slow inputs: the finger state and the local model -------------------------------
    def _on_finger(self, msg: Any) -> None:
        """Real time: the newest finger state (by stamp) replaces the one in use."""
        if self._take_finger(msg):
            self._arrived['finger'] = time.monotonic()

    def _on_contact(self, msg: Any) -> None:
        """Real time: the newest local model replaces the one in use."""
        if self._take_contact(msg):
            self._arrived['contact'] = time.monotonic()

    def _take_finger(self, msg: Any) -> bool:
        return self._take('finger', msg, snapshot, 'a malformed finger state')

    def _take_contact(self, msg: Any) -> bool:
        return self._take('contact', msg, lambda m: local_model(m, self.world.model),
                          'a malformed local scene model (the last good one ages until stale)')

    def _take(self, name: str, msg: Any, decode: Any, what: str) -> bool:
        """
        Put the newer of ``msg`` and the one in use into the world (finger state or model).

        :param decode: message -> the world's value (raises on a malformed message).
        :return: False when ``msg`` is older than the one in use, or malformed.
        """
        old = self._finger_msg if name == 'finger' else self._contact_msg
        if old is not None and to_ns(msg.header.stamp) < to_ns(old.header.stamp):
            self._regressions += 1
            return False
        try:
            value = decode(msg)
        except (ConfigError, TypeError, ValueError, AttributeError) as exc:
            self._warn_input(f'ignoring {what}: {exc}')
            return False
        if name == 'finger':
            self.world.finger, self._finger_msg = value, msg
        else:
            self.world.model, self._contact_msg = value, msg
        self._lost.discard(name)
        return True

    # --- ticks --------------------------------------------------------------------------------
    def _on_tick(self, tick: Tick) -> None:
        now = tick.stamp if self.lockstep else self.get_clock().now().nanoseconds
        got = tick.inputs
        if self.lockstep:
            for name, take in (('finger', self._take_finger), ('contact', self._take_contact)):
                if got.get(name) is not None:
                    take(got[name])
        arrived = None if self.lockstep else arrival_ages(tick)
        if arrived is not None:
            mono = time.monotonic()
            for name in ('finger', 'contact'):
                arrived[name] = mono - self._arrived[name] if name in self._arrived \
                    else math.inf
        js = got.get(TRIGGER)
        w, inp = tick_inputs(self.world, self.geometry, tick.stamp, now, js, self._finger_msg,
                             self._contact_msg, arrived)
        # lockstep: a state or model due at a step that never came leaves the one in use
        # stale until a newer one comes (the estimator or the virtual environment is gone)
        self._lost.update(n for n in tick.missing if n in ('finger', 'contact'))
        if self._lost:
            inp = inp._replace(**{f'{name}_age': math.inf for name in self._lost})
        if not self.lockstep:  # the timing guard sees the wall-clock period (lockstep: nominal)
            if self._last_tick_ns is not None:
                inp = inp._replace(period=(now - self._last_tick_ns) * 1e-9)
            self._last_tick_ns = now
        out = self.ctl.step(inp)
        if self._mixed:  # stepped all the same: the timing guard keeps its averages
            out = self.ctl.hold(STATUS_INVALID, self._mixed)
        self._tick_publish(tick.stamp, out, w)

    def _tick_publish(self, stamp_ns: int, out: ControlOutput, w: WorldAt) -> None:
        hdr = header(stamp_ns, 'base')
        torque = np.array(out.torque, dtype=float)
        tau = M.JointState(header=hdr, name=list(JOINT_NAMES), position=_EMPTY, velocity=_EMPTY,
                           effort=torque)
        fe, cf, cr = w
        st = M.ControllerState(
            header=hdr, seq=self.seq, mode=out.mode, status=out.status,
            status_reason=out.reason, beta=float(out.beta), switch_gain=float(out.switch_gain),
            d_finger=float(out.d_finger), d_ring=float(out.d_ring), delta_x=vec(*out.delta_x),
            tracking_force=vec(*out.tracking_force), env_force=vec(*out.env_force),
            ring_position=point(*out.ring), finger_position=point(*out.finger), torque=torque,
            saturated=bool(out.saturated), loop_delay=float(out.loop_delay),
            delay_bound=float(out.delay_bound),
            finger_radius_used=float(out.finger_radius_used),
            finger_radius_estimate=float(out.radius_estimate),
            finger_radius_confidence=float(out.radius_confidence),
            finger_radius_weight=float(out.radius_weight),
            finger_radius_status=out.radius_status, port_power=float(out.port_power),
            port_energy=float(out.port_energy), passivity=int(out.passivity),
            passivity_damping=float(out.passivity_damping),
            passivity_reason=out.passivity_reason,
            d_finger_center=float(cf.d_center), d_ring_center=float(cr.d_center),
            normal=vec(cf.nx, cf.ny), normal_ring=vec(cr.nx, cr.ny),
            closest_point=point(cf.cx, cf.cy), closest_point_ring=point(cr.cx, cr.cy),
            object_id=cf.object_id, object_id_ring=cr.object_id,
            finger_velocity=vec(fe.vx, fe.vy),
            measurement_age=float(fe.age) if fe.valid else math.inf,
            ring_radius=float(self.ctl.params.ring_radius))
        self.pub_tau.publish(tau)
        self.pub_state.publish(st)
        self.ticks.sent(stamp_ns, (self.pub_tau, tau), (self.pub_state, st))
        self.seq += 1
        ok = out.status == STATUS_OK
        if not ok:
            self._warn(f'zero torque: {out.reason}')
        elif not self._was_ok:
            self.get_logger().info('inputs fresh and valid again: control resumed')
        self._was_ok = ok


def _age(now: int, stamp_ns: int | None) -> float:
    return math.inf if stamp_ns is None else (now - stamp_ns) * 1e-9


def _older(stamp_age: float, arrival_age: float | None) -> float:
    """The age of an input: its stamp's, or the time since it arrived if longer."""
    if arrival_age is None or stamp_age < -SKEW_TOLERANCE:  # a future stamp stays visible
        return stamp_age
    return max(stamp_age, arrival_age)


def _since(stamp_age: float, arrival_age: float | None) -> float:
    """
    The age of a slow input (the finger state, the model): the time since it last came.

    How old its data is, is the measurement age's to say (sampling -> now, with the sensing
    path's latency); what stales the state or the model is that they stopped coming. A future
    stamp stays visible (refused); in lockstep (no arrival times) the stamps say both.
    """
    if arrival_age is None or stamp_age < -SKEW_TOLERANCE:
        return stamp_age
    return arrival_age


def tick_inputs(world: LocalWorld, geometry: Any, stamp: int, now: int, js: Any, fs: Any,
                cs: Any, arrived: dict[str, float] | None = None
                ) -> tuple[WorldAt, ControlInputs]:
    """
    The world at tick ``stamp`` (ns) and the core's inputs, from one tick's messages.

    :param world: the finger state and model in use (``fs`` and ``cs`` are their messages,
        None when none came yet: infinitely old).
    :param now: ns, the clock the ages are taken at (lockstep: the stamp).
    :param js: sensor_msgs/JointState of the tick (None: missing).
    :param arrived: s since each message arrived (wall clock), by tick input name
        (:data:`~ethd_ros.ticks.TRIGGER`, 'finger', 'contact'); None: stamps only (lockstep).
    """
    arr = (lambda name: None) if arrived is None else \
        (lambda name: arrived.get(name, math.inf))
    nan2 = (math.nan, math.nan)
    joints = by_name(js.name, js.position, js.velocity, js.effort) if js is not None else None
    q, dq = (joints.position, joints.velocity) if joints is not None else (nan2, nan2)
    if all(map(math.isfinite, q)):
        ring, j = fk_jacobian(geometry, *q)
        ring_vel = (j[0] * dq[0] + j[1] * dq[1], j[2] * dq[0] + j[3] * dq[1])
    else:
        ring, ring_vel = nan2, nan2
    w = world.at(stamp * 1e-9, ring, ring_vel)
    fe = w.finger
    f_stamp_age = _age(now, to_ns(fs.header.stamp) if fs is not None else None)
    finger_age = _since(f_stamp_age, arr('finger'))
    if fs is not None and fe.valid:
        m_age = float(fs.measurement_age)
        if m_age >= -AGE_EPSILON:  # it has aged since the state; a skew does not make it < 0
            m_age += max(_older(f_stamp_age, arr('finger')), 0.0)
    else:
        m_age = math.inf
    inp = control_inputs(
        q, dq, w,
        joint_age=_older(_age(now, to_ns(js.header.stamp) if js is not None else None),
                         arr(TRIGGER)),
        finger_age=finger_age,
        contact_age=_since(_age(now, to_ns(cs.header.stamp) if cs is not None else None),
                           arr('contact')),
        measurement_age=m_age, stamp=stamp * 1e-9,
        applied=joints.effort if joints is not None else nan2)
    if joints is not None and joints.reason:
        inp = inp._replace(fault=f'joint_states: {joints.reason}')
    return w, inp


def inputs(now: int, js: Any, fs: Any, cs: Any,
           arrived: dict[str, float] | None = None) -> ControlInputs:
    """
    The core's inputs from one tick's messages, the finger state and model taken from them.

    :param js: sensor_msgs/JointState (the tick's stamp), ``fs`` ethd_msgs/FingerState, ``cs``
        ethd_msgs/ContactState (rosbags or rclpy objects; None: missing).
    """
    world = LocalWorld()
    if fs is not None:
        world.finger = snapshot(fs)
    if cs is not None:
        world.model = local_model(cs)
    stamp = to_ns(js.header.stamp) if js is not None else now
    return tick_inputs(world, DeviceParams().geometry, stamp, now, js, fs, cs, arrived)[1]


def main(args: list[str] | None = None) -> None:
    """Run the controller node."""
    run_node(ControllerNode, args)
