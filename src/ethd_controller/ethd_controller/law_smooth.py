"""
The smooth law (eqs 9-10): tracking faded by the adaptive gain beta, force from the ring.

d_f is computed with R_f,max and sets beta (eq 9); there is no Delta X; F_e is eq (10) on the
ring's avatar (unilateral, d_r < 0) with d_r-dot = -n_r . V_r (the controller's ring-velocity
estimate, see :mod:`ethd_controller.controller`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ethd_controller import laws
from ethd_controller.control_law import ControlLaw, LawInputs, LawOutput, register_law

if TYPE_CHECKING:
    from ethd_controller.controller import ControllerParams


@register_law
class SmoothLaw(ControlLaw):
    """Eqs (9)-(10): tracking times beta, plus the ring avatar's wall force."""

    name = 'smooth'
    description = 'tracking faded by beta, force from the ring avatar (eqs 9-10)'
    order = 1
    wall_on_ring = True

    def compute(self, params: ControllerParams, inp: LawInputs) -> LawOutput:
        """
        Beta from the finger's avatar (R_f,max), F_e from the ring's.

        :param params: gains and radii (``finger_radius_max``, ``beta_floor``, ``k_e``,
            ``b_e``).
        :param inp: the tick's kinematics and distances.
        :return: gain beta, Delta X = 0, F_e, d_f, d_r; ``beta`` = beta.
        """
        p = params
        n, v = inp.n_ring, inp.ring_vel
        d_f = inp.d_finger_center - p.finger_radius_max
        d_r = inp.d_ring_center - p.ring_radius
        d_dot = -(n[0] * v[0] + n[1] * v[1])
        fe = laws.env_force(p.k_e, p.b_e, d_r, d_dot, n)
        gain = laws.beta(d_f, p.ring_radius, p.finger_radius_max, p.beta_floor)
        return LawOutput(gain, (0.0, 0.0), fe, d_f, d_r, beta=gain)
