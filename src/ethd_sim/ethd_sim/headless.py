"""
The headless runner: the graph's cores composed in one loop, in the graph's order.

Per control tick k (t = k dt): the ring driver samples the 16 sensors when a 300 Hz scan is
due; the estimator predicts and fuses the scan; the virtual environment computes the distances
of the estimated finger's centre and of the ring's centre (forward kinematics of the encoder
angles); the controller computes the torques; the sim integrates one period with them.
Everything each node would publish is logged, tick by tick, in a :class:`RunLog`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from ethd_controller.controller import ControlInputs, Controller
from ethd_device.device import DeviceParams
from ethd_device.five_bar import fk
from ethd_device.ring_sensors import RingSensors, scan_due
from ethd_estimator.estimator import FingerEstimator, Scan
from ethd_sim.physics import Physics
from ethd_sim.scenario import Scenario

#: Columns logged per control tick (arrays of equal length in RunLog.ticks).
TICK_COLUMNS = (
    't',
    'q1', 'q2', 'dq1', 'dq2', 'effort1', 'effort2',            # /joint_states
    'tau1', 'tau2',                                          # /ethd/joint_torques
    'f_valid', 'f_rx', 'f_ry', 'f_x', 'f_y', 'f_vx', 'f_vy', 'f_radius', 'f_age', 'f_used',
    'c_d_finger', 'c_d_ring', 'c_d_fc', 'c_d_rc', 'c_nx', 'c_ny', 'c_nrx', 'c_nry',
    'c_px', 'c_py', 'c_prx', 'c_pry',                         # /ethd/contact
    'status', 'beta', 'switch_gain', 'd_f', 'd_r', 'dx_x', 'dx_y', 'ft_x', 'ft_y', 'fe_x',
    'fe_y', 'ring_x', 'ring_y', 'saturated',                  # /ethd/controller_state
    'true_x', 'true_y', 'true_vx', 'true_vy', 'fc_x', 'fc_y', 'ref_x', 'ref_y',  # truth
    'true_ring_x', 'true_ring_y',
)


@dataclass
class RunLog:
    """Everything one run published: per-tick columns and the 300 Hz scans."""

    scenario: Scenario
    ticks: dict[str, np.ndarray] = field(default_factory=dict)
    scan_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    scan_counts: np.ndarray = field(default_factory=lambda: np.zeros((0, 16), np.uint16))
    angles: np.ndarray = field(default_factory=lambda: np.zeros(16))
    ring_radius: float = 0.012
    modes: list[str] = field(default_factory=list)
    object_ids: list[tuple[str, str]] = field(default_factory=list)  # (finger's, ring's)


def run(scn: Scenario) -> RunLog:
    """Play one scenario headless; return its log."""
    device = DeviceParams()
    phys = Physics(device, scn.finger, scn.physics, scn.trajectory)
    sensors = RingSensors(ring_radius=scn.physics.ring_radius)
    estimator = FingerEstimator(scn.estimator)
    controller = Controller(scn.controller, device.geometry)
    scene = scn.scene
    rng = np.random.default_rng(scn.seed) if scn.sensor_noise else None
    dt = scn.physics.dt
    n = int(round(scn.duration / dt)) + 1
    cols = {c: np.zeros(n) for c in TICK_COLUMNS}
    scans_t: list[float] = []
    scans_c: list[np.ndarray] = []
    angles = sensors.angles
    geom = device.geometry
    ring_r = scn.controller.ring_radius
    fr_env = scn.controller.finger_radius
    out = phys.output()
    modes = []
    oids = []
    for k in range(n):
        t = k * dt
        q, dq = out.q_meas, out.dq_meas
        ring = fk(geom, *q)
        scan = None
        if scan_due(k, 1.0 / dt):
            counts = sensors.read(phys.finger_in_ring(), scn.finger.radius, rng)
            scans_t.append(t)
            scans_c.append(counts)
            scan = Scan(counts, angles, ring, t)
        fe = estimator.tick(t, scan)
        cf = scene.contact(fe.x, fe.y, fr_env)
        cr = scene.contact(ring[0], ring[1], ring_r)
        co = controller.step(ControlInputs(
            q, dq, (fe.x, fe.y), (fe.vx, fe.vy), cf.d_center, (cf.nx, cf.ny),
            cr.d_center, (cr.nx, cr.ny), 0.0, 0.0, 0.0, fe.age if fe.valid else math.inf))
        modes.append(co.mode)
        oids.append((cf.object_id, cr.object_id))
        row = (t, q[0], q[1], dq[0], dq[1], out.effort[0], out.effort[1],
               co.torque[0], co.torque[1],
               fe.valid, fe.ring_x, fe.ring_y, fe.x, fe.y, fe.vx, fe.vy, fe.radius, fe.age,
               fe.used,
               cf.d, cr.d, cf.d_center, cr.d_center, cf.nx, cf.ny, cr.nx, cr.ny,
               cf.cx, cf.cy, cr.cx, cr.cy,
               co.status, co.beta, co.switch_gain, co.d_finger, co.d_ring, co.delta_x[0],
               co.delta_x[1], co.tracking_force[0], co.tracking_force[1], co.env_force[0],
               co.env_force[1], co.ring[0], co.ring[1], co.saturated,
               out.finger[0], out.finger[1], out.finger_vel[0], out.finger_vel[1],
               out.contact_force[0], out.contact_force[1], out.reference[0], out.reference[1],
               out.ring[0], out.ring[1])
        for c, v in zip(TICK_COLUMNS, row):
            cols[c][k] = v
        out = phys.step(co.torque)
    log = RunLog(scn, cols, np.array(scans_t), np.array(scans_c, dtype=np.uint16), angles,
                 sensors.ring_radius, modes, oids)
    return log
