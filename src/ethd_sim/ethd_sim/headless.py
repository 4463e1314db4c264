"""
The headless runner: the graph's cores composed in one loop, in the graph's order.

Per control tick k (t = k dt): the ring driver samples the 16 sensors when a 300 Hz scan is
due (and delivers it ``sensors.latency`` later, rounded to ticks); when a scan is delivered at
k the estimator fuses it into the Kalman state of step k (``ethd/finger``) and the virtual
environment makes its local model of the scene around that state (``ethd/contact``, used from
step k + 1); the controller extrapolates the newest finger state to k, evaluates the newest
model there (:mod:`ethd_controller.local_world`, which state and model:
:mod:`ethd_device.step_inputs`) and computes the torques; the sim integrates one period with
the torque the drive applies. With a scenario's ``delay`` the torques and the joint states go
through the links of :mod:`ethd_sim.transport_delay`, as in the sim node: the controller and
the estimator see step k - round(delay.sensing / dt)'s joint state, the drive applies the
command the torque link releases at k. Everything each node would publish is logged in a
:class:`RunLog`: the 1 kHz topics tick by tick, the finger states and contacts as streams of
their own, through the one schema (:mod:`ethd_bag.schema`).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from ethd_bag.schema import (
    CONTACT,
    FINGER,
    Stream,
    StreamColumns,
    TickColumns,
    tick_columns,
    tick_labels,
)
from ethd_controller.controller import Controller, ControlOutput
from ethd_controller.local_world import LocalWorld, control_inputs, world_fields
from ethd_device.device import DeviceParams
from ethd_device.five_bar import fk_jacobian
from ethd_device.ring_sensors import RingSensors, latency_ticks, scan_due
from ethd_device.step_inputs import MODEL_DELAY_STEPS
from ethd_estimator.estimator import FingerEstimator, FingerSnapshot, Scan, finger_at
from ethd_sim.physics import Physics
from ethd_sim.scenario import Scenario
from ethd_sim.transport_delay import sensing_link, torque_link
from ethd_virtual_env.local_model import DEFAULT_REACH, LocalModel, build_model
from ethd_virtual_env.scene import Contact

#: Columns and labels logged per control tick (see ethd_bag.schema).
TICK_COLUMNS = tick_columns()
TICK_LABELS = tick_labels()


@dataclass
class RunLog:
    """Everything one run published: per-tick columns and labels, and the 300 Hz scans."""

    scenario: Scenario
    ticks: dict[str, np.ndarray]           # TICK_COLUMNS
    labels: dict[str, list[str]]           # TICK_LABELS
    streams: dict[str, Stream]             # ethd/finger, ethd/contact: a row per message
    scan_t: np.ndarray                     # s
    scan_counts: np.ndarray                # one row of raw counts per scan
    angles: np.ndarray                     # rad, the sensors' angles
    ring_radius: float                     # m, the sensors' circle


def finger_fields(snap: FingerSnapshot, method: str) -> dict[str, Any]:
    """What the estimator node publishes for the snapshot ``snap`` (FingerState's fields)."""
    fe = finger_at(snap, snap.stamp, snap.ring, (math.nan, math.nan))
    ring = snap.frame == 'ring'
    nan = math.nan
    return {'valid': snap.valid, 'position_ring': (snap.x, snap.y) if ring else
            (snap.meas_x, snap.meas_y), 'position_base': (fe.x, fe.y),
            'velocity': (nan, nan) if ring else (snap.vx, snap.vy), 'radius': snap.radius,
            'measurement_age': fe.age if snap.valid else math.inf, 'method': method,
            'sensors_used': snap.used, 'fit_residual': snap.residual,
            'frame': snap.frame, 'velocity_ring': (snap.vx, snap.vy) if ring else (nan, nan),
            'covariance': snap.covariance, 'ring_position': snap.ring}


def controller_fields(co: ControlOutput) -> dict[str, Any]:
    """What the controller node publishes for the output ``co`` (ControllerState's fields)."""
    return {'mode': co.mode, 'status': co.status, 'status_reason': co.reason, 'beta': co.beta,
            'switch_gain': co.switch_gain, 'd_finger': co.d_finger, 'd_ring': co.d_ring,
            'delta_x': co.delta_x, 'tracking_force': co.tracking_force,
            'env_force': co.env_force, 'ring_position': co.ring, 'finger_position': co.finger,
            'torque': co.torque, 'saturated': co.saturated, 'loop_delay': co.loop_delay,
            'delay_bound': co.delay_bound, 'finger_radius_used': co.finger_radius_used,
            'finger_radius_estimate': co.radius_estimate,
            'finger_radius_confidence': co.radius_confidence,
            'finger_radius_weight': co.radius_weight, 'finger_radius_status': co.radius_status,
            'port_power': co.port_power, 'port_energy': co.port_energy,
            'passivity': co.passivity, 'passivity_damping': co.passivity_damping,
            'passivity_reason': co.passivity_reason}


def contact_fields(cf: Contact, cr: Contact, model: LocalModel) -> dict[str, Any]:
    """What the virtual environment publishes for a finger state: contacts and local model."""
    return {'d_finger': cf.d, 'd_ring': cr.d, 'd_finger_center': cf.d_center,
            'd_ring_center': cr.d_center, 'normal': (cf.nx, cf.ny), 'normal_ring': (cr.nx, cr.ny),
            'closest_point': (cf.cx, cf.cy), 'closest_point_ring': (cr.cx, cr.cy),
            'object_id': cf.object_id, 'object_id_ring': cr.object_id,
            'finger_radius': model.finger_radius, 'ring_radius': model.ring_radius,
            'blend_radius': model.scene.blend_radius, 'reach': model.reach,
            'scene_version': model.version, 'ramp_scale': model.ramp_scale,
            'ramp_rate': model.ramp_rate}


def model_for(scene: Any, snap: FingerSnapshot, finger_radius: float, ring_radius: float,
              reach: float = DEFAULT_REACH) -> tuple[LocalModel, Contact, Contact]:
    """
    What the virtual environment makes of a finger state: its local model and the contacts.

    The contacts are those of the whole scene at the state's finger and the scan's ring.
    """
    fe = finger_at(snap, snap.stamp, snap.ring, (0.0, 0.0))
    finger = (fe.x, fe.y)
    model = build_model(scene, snap.stamp, finger, snap.ring, reach,
                        finger_radius=finger_radius, ring_radius=ring_radius)
    return (model, scene.contact(finger[0], finger[1], finger_radius),
            scene.contact(snap.ring[0], snap.ring[1], ring_radius))


def run(scn: Scenario) -> RunLog:
    """Play one scenario headless; return its log."""
    device = DeviceParams()
    phys = Physics(device, scn.finger, scn.physics, scn.trajectory)
    sensors = RingSensors(ring_radius=scn.physics.ring_radius, count=scn.estimator.sensor_count)
    estimator = FingerEstimator(scn.estimator)
    controller = Controller(scn.controller, device.geometry)
    scene = scn.scene
    rng = np.random.default_rng(scn.seed) if scn.sensor_noise else None
    dt = scn.physics.dt
    n = int(round(scn.duration / dt)) + 1
    log = TickColumns(n)
    fingers, contacts = StreamColumns(FINGER), StreamColumns(CONTACT)
    scans_t: list[float] = []
    scans_c: list[np.ndarray] = []
    angles = sensors.angles
    geom = device.geometry
    ring_r = scn.controller.ring_radius
    fr_env = scn.controller.finger_radius
    method = scn.estimator.method
    out = phys.output()
    drive = torque_link(scn.delay, dt, scn.seed)  # controller -> drive
    sensed = sensing_link(scn.delay, dt, out)      # drive -> controller: joint_states
    lag = latency_ticks(scn.sensor_latency, 1.0 / dt)
    pending: deque[tuple[int, Scan]] = deque()  # scans sampled, not yet delivered
    models: deque[tuple[int, LocalModel]] = deque()  # models made, not yet in use
    world = LocalWorld()
    step_ns = int(round(dt * 1e9))  # the graph's stamps: k steps of whole nanoseconds
    for k in range(n):
        t = k * dt
        tw = (k * step_ns) * 1e-9   # the time the finger states and models carry
        js = sensed.step(k, out)  # the joint state published at k
        q, dq = js.q_meas, js.dq_meas
        ring, jac = fk_jacobian(geom, *q)
        ring_vel = (jac[0] * dq[0] + jac[1] * dq[1], jac[2] * dq[0] + jac[3] * dq[1])
        if scan_due(k, 1.0 / dt):
            counts = sensors.read(phys.finger_in_ring(), scn.finger.radius, rng,
                                  scn.sensor_noise_scale)
            scans_t.append(t)
            scans_c.append(counts)
            pending.append((k + lag, Scan(counts, angles, ring, tw)))
        while models and models[0][0] <= k:
            world.model = models.popleft()[1]
        if pending and pending[0][0] <= k:
            scan = pending.popleft()[1]
            snap = world.finger = estimator.update(tw, scan)
            fingers.add(t, finger_fields(snap, method))
            model, cf, cr = model_for(scene, snap, fr_env, ring_r)
            contacts.add(t, contact_fields(cf, cr, model))
            models.append((k + MODEL_DELAY_STEPS, model))
        w = world.at(tw, ring, ring_vel)
        co = controller.step(control_inputs(q, dq, w, **world.ages(), stamp=tw,
                                            applied=tuple(js.effort)))
        log.add(k, t, {
            'joint_states': {'position': q, 'velocity': dq, 'effort': js.effort},
            'ethd/controller_state': controller_fields(co) | world_fields(w, ring_r),
            'ethd/joint_torques': {'effort': co.torque},
            'ethd/finger_truth': {
                'position': out.finger, 'velocity': out.finger_vel,
                'radius': scn.finger.radius, 'contact_force': out.contact_force,
                'position_ring': (out.finger[0] - out.ring[0], out.finger[1] - out.ring[1]),
                'ring_position': out.ring, 'reference': out.reference},
        })
        out = phys.step(drive.step(k, co.torque))
    return RunLog(scn, log.columns, log.labels,
                  {FINGER.name: fingers.arrays(), CONTACT.name: contacts.arrays()},
                  np.array(scans_t),
                  np.array(scans_c, dtype=np.uint16).reshape(len(scans_c), len(angles)),
                  np.asarray(angles), sensors.ring_radius)
