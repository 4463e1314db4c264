"""
Passivity observer and controller on the device port (Hannaford & Ryu, IEEE T-RA 18(1), 2002).

The port is where the device meets the operator: the force F the device applies there (the
commanded end-effector force J^-T tau, F_t + F_e after saturation) and the ring's velocity V_r
(the controller's encoder estimate). The power the operator puts into the device is
P = -F . V_r; the observer sums it per tick, E_k = E_(k-1) + P_k dt. A one-port is passive
when E >= 0 at all times: a virtual wall K x + B x-dot stores K x^2 / 2 and dissipates
B x-dot^2, so E stays >= 0; a sampled, delayed wall can return more than it took (E < 0,
"active"), which is what makes contact bounce or chatter.

The observer runs per contact episode: E restarts at 0 on every tick where the law renders no
force (|F_e| = 0), so the tracking controller's work in free space (it moves the ring after
the finger, by design) is not counted, and an episode that ends with E < 0 returned energy.

The passivity controller (``passivity_control`` true) adds, when E < 0, the damping
alpha = -E / (dt |V_r|^2), at most ``passivity_damping_max`` (N.s/m), as the force
F_pc = -alpha V_r; the energy it dissipates, alpha |V_r|^2 dt, is added to E in the same tick.
The controller then saturates the torque as always. A non-finite power or energy (an
overflow, a NaN velocity) resets the observer and applies no damping (verdict ``invalid``).

Pure module: no rclpy.
"""

from __future__ import annotations

import math
from typing import NamedTuple

#: observer verdicts (the values of ControllerState.passivity)
VERDICT_IDLE, VERDICT_PASSIVE, VERDICT_ACTIVE, VERDICT_INVALID = 0, 1, 2, 3
VERDICT_NAMES = {VERDICT_IDLE: 'idle', VERDICT_PASSIVE: 'passive', VERDICT_ACTIVE: 'active',
                 VERDICT_INVALID: 'invalid'}
#: J, an episode's energy above -ENERGY_TOLERANCE counts as passive (rounding)
ENERGY_TOLERANCE = 1e-9
#: m/s, below this ring speed the controller applies no damping (alpha would blow up)
SPEED_MIN = 1e-6
#: J, |E| above this is an overflow (far beyond anything the device can store)
ENERGY_MAX = 1e6


class PassivityState(NamedTuple):
    """One tick of the observer."""

    power: float                    # W, P = -F . V_r, the operator's power into the device
    energy: float                   # J, E of the episode (after the controller's dissipation)
    verdict: int                    # VERDICT_*
    damping: float                  # N.s/m, alpha applied this tick (0: none)
    force: tuple[float, float]      # N, F_pc = -alpha V_r
    reason: str = ''                # why invalid


class PassivityObserver:
    """Per-episode energy observer, optional Hannaford-Ryu damping."""

    def __init__(self, dt: float, control: bool = False, damping_max: float = 0.0) -> None:
        """
        Create the observer (E = 0).

        :param dt: s, the tick period.
        :param control: apply the passivity controller.
        :param damping_max: N.s/m, the largest alpha.
        """
        self.dt, self.control, self.damping_max = dt, control, damping_max
        self.energy = 0.0

    def configure(self, dt: float, control: bool, damping_max: float) -> None:
        """New settings; the episode's energy is kept."""
        self.dt, self.control, self.damping_max = dt, control, damping_max

    def reset(self) -> None:
        """Start a new episode (E = 0)."""
        self.energy = 0.0

    def step(self, force: tuple[float, float], vel: tuple[float, float],
             in_contact: bool) -> PassivityState:
        """
        One tick.

        :param force: N, the force the device applies at the port (before F_pc).
        :param vel: m/s, V_r.
        :param in_contact: the law renders a force this tick (else the episode ends: E = 0).
        :return: power, energy, verdict, damping and F_pc.
        """
        power = -(force[0] * vel[0] + force[1] * vel[1])
        if not math.isfinite(power):
            self.energy = 0.0
            return PassivityState(power, 0.0, VERDICT_INVALID, 0.0, (0.0, 0.0),
                                  'passivity observer: port power NaN/inf')
        if not in_contact:
            self.energy = 0.0
            return PassivityState(power, 0.0, VERDICT_IDLE, 0.0, (0.0, 0.0))
        e = self.energy + power * self.dt
        if not (math.isfinite(e) and abs(e) <= ENERGY_MAX):
            self.energy = 0.0
            return PassivityState(power, 0.0, VERDICT_INVALID, 0.0, (0.0, 0.0),
                                  f'passivity observer: energy overflow ({e:.3g} J)')
        alpha = 0.0
        v2 = vel[0] * vel[0] + vel[1] * vel[1]
        if self.control and e < 0.0 and v2 > SPEED_MIN * SPEED_MIN:
            alpha = min(-e / (self.dt * v2), self.damping_max)
            e += alpha * v2 * self.dt
        self.energy = e
        verdict = VERDICT_ACTIVE if e < -ENERGY_TOLERANCE else VERDICT_PASSIVE
        return PassivityState(power, e, verdict, alpha, (-alpha * vel[0], -alpha * vel[1]))
