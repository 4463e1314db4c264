"""
The simulated world: device, motors, encoders, the operator's finger, finger-ring contact.

Simulated: rigid-body dynamics of the device (lumped model of ``ethd_device.device``) with
viscous and Coulomb joint friction, motor torque saturation, 1,000-line quadrature encoders
behind the transmission, the drive's velocity estimate (filtered encoder difference); the
operator's finger as a mass-spring-damper (the arm), optionally with a fingertip body on it,
that follows a scripted target and is pushed by the ring; the contact between the finger (a
disc of the true radius) and the ring's inner surface as a unilateral spring-damper. Not
simulated: the virtual wall acting on the finger directly (it acts only through the device),
motor electrical dynamics, link flexibility, gravity (assumed compensated), sensor crosstalk.
Integration: semi-implicit Euler with ``substeps`` per control period.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import NamedTuple

from ethd_device.device import (
    CONTROL_RATE,
    OPERATOR_DAMPING,
    OPERATOR_MASS,
    RING_RADIUS,
    DeviceParams,
)
from ethd_device.five_bar import fk, fk_jacobian, ik
from ethd_sim.trajectory import Trajectory

#: A fingertip of :class:`FingerParams` from Hajian & Howe 1997 (the low-force end): kg, N/m,
#: N.s/m. Opt-in (``finger.tip_mass=0.006``): the default operator is one body (README).
TIP_MASS = 0.006
TIP_STIFFNESS = 250.0
TIP_DAMPING = 2.0


@dataclass(frozen=True)
class FingerParams:
    """
    The operator's finger: true geometry, the fingertip, and the arm that holds it.

    Two bodies in series when ``tip_mass`` > 0 (opt-in; see below):

    - **the arm** (hand and forearm, mass ``mass``) is held on the scripted target by its
      endpoint impedance ``stiffness``/``damping``. Values: van Beek, Bergmann Tiest, Mugge &
      Kappers, "Haptic perception of force magnitude and its relation to postural arm dynamics
      in 3D", Sci. Rep. 5:18004 (2015), mass-damper-spring fit of the arm holding a haptic
      device, the example trial of their Fig. 3: M = 0.554 kg, B = 6.45 N.s/m, K = 135 N/m
      (their fits vary with direction and subject; the range in ``RANGES`` and the README is
      approximate);
    - **the fingertip** (mass ``tip_mass``), which the ring touches, hangs on the arm through
      the finger's own impedance ``tip_stiffness``/``tip_damping`` (its joints and tendons).
      Values: Hajian & Howe, "Identification of the mechanical impedance at the human finger
      tip", J. Biomech. Eng. 119:109-114 (1997), index finger in extension, a second-order
      fit at the tip: a few grams, damping of a few N.s/m and a stiffness of a few hundred
      N/m that grow with the finger's force. We use 6 g, 2 N.s/m and 250 N/m, the low-force
      end (the operator touches lightly); these are the ranges as summarised in the
      literature, not re-derived from the paper's tables here.

    ``tip_mass = 0`` (the default) gives the one-body model, the fingertip rigid on the arm.
    The two-body model is opt-in because, measured with ``fig09_switch`` (default profile),
    the literature fingertip makes the switch law's steady contact oscillate (F_e ripple
    9 N peak to peak against 0.25 N with one body; 0.43 N with ``tip_damping`` 6 N.s/m), and
    it barely changes the paper profile's overshoots and touches (contact 0.68-0.73 N against
    0.68 N with one body, release 0.65-0.73 N against 0.47 N, 1 touch, for tip stiffness
    250-1500 N/m and tip mass 6-15 g). Which of the two a real fingertip
    on this ring does is not known without the device.
    The pad (the contact between the fingertip and the ring) is
    :class:`PhysicsParams`' ``contact_stiffness``/``contact_damping``.
    """

    radius: float = 0.0075      # m, true finger radius (the controller never sees it)
    mass: float = OPERATOR_MASS  # kg, arm endpoint mass (van Beek et al. 2015): 0.554
    stiffness: float = 135.0    # N/m, arm endpoint stiffness on the target trajectory
    damping: float = OPERATOR_DAMPING  # N.s/m, arm endpoint damping: 6.45
    tip_mass: float = 0.0       # kg, fingertip; 0 (default): one body; TIP_MASS: Hajian & Howe
    tip_stiffness: float = TIP_STIFFNESS  # N/m, finger between arm and tip
    tip_damping: float = TIP_DAMPING      # N.s/m


@dataclass(frozen=True)
class PhysicsParams:
    """World constants."""

    contact_stiffness: float = 4000.0  # N/m, finger pad against the ring
    contact_damping: float = 4.0       # N.s/m
    substeps: int = 5                  # integration steps per control period
    velocity_filter_hz: float = 150.0  # Hz, drive's filter on the encoder difference
    ring_radius: float = RING_RADIUS   # m, inner radius of the real ring
    dt: float = 1.0 / CONTROL_RATE     # s, control period


class SimOutput(NamedTuple):
    """What the sim reports after a step."""

    t: float                        # s
    q_meas: tuple[float, float]     # rad, quantised encoder angles
    dq_meas: tuple[float, float]    # rad/s, drive velocity estimate
    effort: tuple[float, float]     # N.m, torque applied (after saturation)
    ring: tuple[float, float]       # m, true ring centre
    finger: tuple[float, float]     # m, true finger centre
    finger_vel: tuple[float, float]  # m/s
    contact_force: tuple[float, float]  # N, force of the ring on the finger
    reference: tuple[float, float]  # m, operator's target


class Physics:
    """Integrates the device and the finger, one control period at a time."""

    def __init__(self, device: DeviceParams, finger: FingerParams, physics: PhysicsParams,
                 trajectory: Trajectory) -> None:
        """Start at rest with the ring centred on the finger at the trajectory's start."""
        self.dev, self.fp, self.pp, self.traj = device, finger, physics, trajectory
        x0, y0, _, _ = trajectory.at(0.0)
        self.q = list(ik(device.geometry, x0, y0))
        self.dq = [0.0, 0.0]
        self.xf = [x0, y0]   # fingertip (the body the ring touches)
        self.vf = [0.0, 0.0]
        self._xh = [x0, y0]  # arm endpoint (two bodies only: with tip_mass 0 it is the tip)
        self._vh = [0.0, 0.0]
        self.t = 0.0
        self._q_meas_prev = self._quantised()
        self._dq_filt = [0.0, 0.0]
        self._velocity_alpha = physics.dt / (physics.dt + 1.0 / (
            2.0 * math.pi * physics.velocity_filter_hz))
        self._effort = (0.0, 0.0)
        self._fc = (0.0, 0.0)

    def _contact(self, rx: float, ry: float, vrx: float, vry: float) -> tuple[float, float]:
        """Force of the ring on the finger."""
        dx, dy = self.xf[0] - rx, self.xf[1] - ry
        dist = math.hypot(dx, dy)
        pen = dist + self.fp.radius - self.pp.ring_radius
        if pen <= 0.0 or dist < 1e-12:
            return 0.0, 0.0
        ux, uy = dx / dist, dy / dist
        pen_rate = (self.vf[0] - vrx) * ux + (self.vf[1] - vry) * uy
        mag = self.pp.contact_stiffness * pen + self.pp.contact_damping * pen_rate
        if mag <= 0.0:
            return 0.0, 0.0
        return -mag * ux, -mag * uy

    def step(self, torque: tuple[float, float]) -> SimOutput:
        """Apply ``torque`` (N.m, saturated here) for one control period."""
        dev, pp = self.dev, self.pp
        lim = dev.torque_limit
        tau = (min(max(torque[0], -lim), lim) if math.isfinite(torque[0]) else 0.0,
               min(max(torque[1], -lim), lim) if math.isfinite(torque[1]) else 0.0)
        h = pp.dt / pp.substeps
        geom = dev.geometry
        q, dq = self.q, self.dq
        fc = (0.0, 0.0)
        viscous, coulomb, cv = dev.viscous, dev.coulomb, dev.coulomb_velocity
        tanh = math.tanh
        # mass_matrix's M(q) = diag(I_j) + m_tip J^T J, inlined (its properties once a step)
        mt, ij = dev.tip_mass, dev.joint_inertia
        contact, operator = self._contact, self._operator
        for _ in range(pp.substeps):
            (rx, ry), (j11, j12, j21, j22) = fk_jacobian(geom, q[0], q[1])
            dq0, dq1 = dq
            fc = contact(rx, ry, j11 * dq0 + j12 * dq1, j21 * dq0 + j22 * dq1)
            f0, f1 = fc
            # reaction on the ring: -fc, to the joints through J^T
            t0 = tau[0] + -(j11 * f0 + j21 * f1) - viscous * dq0 - coulomb * tanh(dq0 / cv)
            t1 = tau[1] + -(j12 * f0 + j22 * f1) - viscous * dq1 - coulomb * tanh(dq1 / cv)
            m11 = ij + mt * (j11 * j11 + j21 * j21)
            m12 = mt * (j11 * j12 + j21 * j22)
            m22 = ij + mt * (j12 * j12 + j22 * j22)
            det = m11 * m22 - m12 * m12
            dq0 += h * ((m22 * t0 - m12 * t1) / det)
            dq1 += h * ((-m12 * t0 + m11 * t1) / det)
            dq[0], dq[1] = dq0, dq1
            q[0] += h * dq0
            q[1] += h * dq1
            operator(h, fc)
            self.t += h
        self.t = round(self.t / pp.dt) * pp.dt  # no drift of the float clock
        self._effort = tau
        self._fc = fc
        self._sample_encoders()
        return self.output()

    def _operator(self, h: float, fc: tuple[float, float]) -> None:
        """
        Advance the operator's arm and fingertip by ``h`` under the ring's force ``fc``.

        Arm (mass M, endpoint impedance K_a, B_a to the target p):
        M a_h = K_a (p - x_h) + B_a (v_p - v_h) + f_ht; fingertip (mass m, on the arm through
        K_t, B_t): m a_t = K_t (x_h - x_t) + B_t (v_h - v_t) + f_c, with f_ht the reaction
        -(K_t (x_h - x_t) + B_t (v_h - v_t)). With ``tip_mass`` 0 the tip is the arm:
        M a = K_a (p - x) + B_a (v_p - v) + f_c. Semi-implicit Euler.
        """
        fp = self.fp
        px, py, pvx, pvy = self.traj.at(self.t)
        xf, vf, xh, vh = self.xf, self.vf, self._xh, self._vh
        if fp.tip_mass <= 0.0:
            ax = (fp.stiffness * (px - xf[0]) + fp.damping * (pvx - vf[0]) + fc[0]) / fp.mass
            ay = (fp.stiffness * (py - xf[1]) + fp.damping * (pvy - vf[1]) + fc[1]) / fp.mass
            vf[0] += h * ax
            vf[1] += h * ay
            xf[0] += h * vf[0]
            xf[1] += h * vf[1]
            return
        for i, (p, pv) in enumerate(((px, pvx), (py, pvy))):
            link = fp.tip_stiffness * (xh[i] - xf[i]) + fp.tip_damping * (vh[i] - vf[i])
            a_h = (fp.stiffness * (p - xh[i]) + fp.damping * (pv - vh[i]) - link) / fp.mass
            a_t = (link + fc[i]) / fp.tip_mass
            vh[i] += h * a_h
            vf[i] += h * a_t
            xh[i] += h * vh[i]
            xf[i] += h * vf[i]

    @property
    def xh(self) -> list[float]:
        """The arm endpoint, m (with ``tip_mass`` 0 the fingertip itself)."""
        return self.xf if self.fp.tip_mass <= 0.0 else self._xh

    def _sample_encoders(self) -> None:
        """The drive's once-per-period encoder read and filtered-difference velocity."""
        qm = self._quantised()
        a = self._velocity_alpha
        for i in range(2):
            raw = (qm[i] - self._q_meas_prev[i]) / self.pp.dt
            self._dq_filt[i] += a * (raw - self._dq_filt[i])
        self._q_meas_prev = qm

    def _quantised(self) -> tuple[float, float]:
        res = self.dev.encoder_resolution
        return (round(self.q[0] / res) * res, round(self.q[1] / res) * res)

    def output(self) -> SimOutput:
        """The sensors' view of the current state (no side effects: may be called anytime)."""
        qm = self._q_meas_prev
        ring = fk(self.dev.geometry, *self.q)
        ref = self.traj.at(self.t)
        return SimOutput(self.t, qm, (self._dq_filt[0], self._dq_filt[1]), self._effort, ring,
                         (self.xf[0], self.xf[1]), (self.vf[0], self.vf[1]), self._fc,
                         (ref[0], ref[1]))

    def finger_in_ring(self) -> tuple[float, float]:
        """True finger centre in the ring frame, m (for the sensor model)."""
        rx, ry = fk(self.dev.geometry, *self.q)
        return self.xf[0] - rx, self.xf[1] - ry
