"""
Bounds on what the controller can command: a Cartesian force limit, and gains that ramp.

Pure Python (no rclpy).

- **Force limit.** The force the device puts on the ring (and through it on the finger) is
  F = J^-T tau. Whatever the law, the delay or a fault upstream asks, the torque is scaled down
  (direction kept) so that |F| <= ``force_limit`` before each joint's saturation. The default,
  8 N, is 1.5 times the largest F_e of the paper's four experiments in either hardware profile
  (5.3 N, headless) and under the 9 N the fault soak holds the finger to: the rendering of the
  paper's scenes never meets it, a limit cycle or a deep push does.
- **Gains scheduled on the loop's delay.** For a PD ``K + B s`` on an inertia, K / r^2 and
  B / r keep the phase margin and move the gain crossover to w_c / r: the delay margin becomes
  r times larger, exactly. When the measured loop delay is r times the timing guard's bound
  (1 < r <= ``gain_schedule_max``), every loop's gains (K_t, B_t, K_e, B_e) are scaled so: the
  ring tracks and renders the wall more softly but stays stable; beyond, zero torque
  (STATUS_TIMING). Measured headless (``ethd sweep --named delay_margin``): with 6 ms of
  torque delay the smooth law's wall limit-cycled with 28.5 N on the finger and the guard's
  zero torque let the finger hit the still ring (10 N); scheduled, 3.6 N.
- **Gain ramps.** A gain set at run time (k_t, b_t, k_e, b_e, beta_floor) comes in linearly over
  ``gain_ramp`` s from the value in use, as a scene change does: a stiffer wall set while the
  finger presses on it does not jump the torque in one tick. A change during a ramp starts a new
  one from where the gains are.
"""

from __future__ import annotations

from dataclasses import replace
import math
from typing import Any

from ethd_controller import laws

#: the gains that ramp in (the others, e.g. radii and timeouts, take effect at once)
RAMPED = ('k_t', 'b_t', 'k_e', 'b_e', 'beta_floor')
#: N, the default Cartesian force limit
FORCE_LIMIT = 8.0
#: N, range of ``force_limit``
FORCE_LIMIT_RANGE = (0.1, 100.0)
#: s, the default gain ramp
GAIN_RAMP = 0.5


def limit_force(jac: tuple[float, float, float, float], tau: tuple[float, float],
                limit: float) -> tuple[tuple[float, float], bool]:
    """
    ``tau`` scaled so that the Cartesian force J^-T tau is at most ``limit`` (N) in norm.

    :return: (the torque, whether it was scaled).
    """
    fx, fy = laws.transpose_solve(jac, tau)
    norm = math.hypot(fx, fy)
    if not norm > limit:  # also for NaN: the caller refuses non-finite torques
        return tau, False
    k = limit / norm
    return (k * tau[0], k * tau[1]), True


def _mix(a: Any, b: Any, w: float) -> Any:
    if isinstance(a, tuple):
        return tuple(x + w * (y - x) for x, y in zip(a, b))
    return a + w * (b - a)


class GainRamp:
    """The gains in use while a run-time change ramps in (one :meth:`tick` per control tick)."""

    def __init__(self) -> None:
        """No ramp running."""
        self._from: dict[str, Any] = {}
        self._ticks = 0
        self._done = 0

    @property
    def running(self) -> bool:
        """A change is still ramping in."""
        return self._done < self._ticks

    def start(self, in_use: Any, new: Any, duration: float, dt: float) -> None:
        """
        Ramp from the gains in use to ``new``'s over ``duration`` s.

        :param in_use: the parameters the last tick ran with (:meth:`apply`'s result).
        :param new: the new parameters (ControllerParams).
        """
        changed = {n: getattr(in_use, n) for n in RAMPED if getattr(in_use, n) != getattr(new, n)}
        ticks = int(round(duration / dt)) if duration > 0 else 0
        if not changed or ticks <= 0:
            self._from, self._ticks, self._done = {}, 0, 0
            return
        self._from, self._ticks, self._done = changed, ticks, 0

    def tick(self) -> None:
        """One control period has passed."""
        if self._done < self._ticks:
            self._done += 1

    def apply(self, params: Any) -> Any:
        """``params`` with the ramped gains as they are at this tick."""
        if not self.running:
            return params
        w = self._done / self._ticks
        return replace(params, **{n: _mix(v, getattr(params, n), w)
                                  for n, v in self._from.items()})


def scheduled(params: Any, r: float) -> Any:
    """``params`` with every loop's gains scaled for a delay ``r`` times the bound (K/r^2, B/r)."""
    if r <= 1.0:
        return params
    k, b = 1.0 / (r * r), 1.0 / r
    return replace(params, k_t=tuple(x * k for x in params.k_t),
                   b_t=tuple(x * b for x in params.b_t), k_e=tuple(x * k for x in params.k_e),
                   b_e=tuple(x * b for x in params.b_e))
