"""
The controller watching its own timing: a delay bound derived from the gains, and a fallback.

A sampled PD loop tolerates a limited delay. Each loop the controller closes is a PD on an
inertia: the tracking PD on each joint (K_t, B_t on the joint's inertia, eqs 1-2) and the
virtual wall (K_e, B_e, eqs 6 and 10) on the end-effector's apparent mass with the operator's
hand on it (a wall force is rendered to a finger in contact: the arm's endpoint mass and
damping, 0.554 kg and 6.45 N.s/m, add to the loop's). For
``K + B s`` on ``1 / (I s^2)`` the gain crossover is where ``I w^2 = |K + j B w|``::

    w_c^2 = (B^2 + sqrt(B^4 + 4 I^2 K^2)) / (2 I^2)

the phase margin is the PD's phase there, ``PM = atan2(B w_c, K)``, and a pure delay of
``PM / w_c`` uses it all up (the delay margin). With the device's inertias at the workspace
centre and the paper's gains the margins are 9.0 ms (joint 1), 12.6 ms (joint 2) and 14.2 ms
(the wall, K_e = 1000 N/m, B_e = 10 N.s/m on 72 g of ring and the operator's hand; 6.3 ms on
the ring alone). The controller allows ``timing_margin`` (1 by default: the average delay may
use the smallest margin, not more) of the smallest: 9.0 ms. The chain at 360 Hz with 12 ms of
latency, in which the ring was seen to swing over 90 mm, is at 16 ms.

What is measured, each tick: the tick period T (wall clock in real time) and the input latency
L (the joint state's age when the tick runs, which includes the wait for the finger and the
contact). The effective loop delay is the time-average of the age of the command in force
(from the sample it was computed from) plus one nominal period: between two ticks the command
of the earlier one, L_(k-1) old when it was computed, ages by T_k (on average L_(k-1) + T_k / 2
over that interval), and the drive takes it at its next step and holds it for a step (half a
nominal period each). At a steady period that is ``L + 1.5 T``. The average is first-order over
``timing_window`` s (0.5 s), each interval weighted by its duration. A hole of P s (no tick)
moves it by about (P / window)(L + P / 2): the command really was that old for that long. (The
guard's first form weighted the latency of the tick that ends a hole, itself about P when the
chain was held up, and 1.5 x the period by the hole's duration: about 2.5 P^2 / window, five
times the hole's real share, so that one 30 ms hiccup of the process held the torque at zero
for 0.5-1 s.) Past the bound the controller commands zero torque (STATUS_TIMING, with the
numbers in the reason); once the average has been below 80 % of the bound for
``timing_recover`` s, the torque ramps back in over ``torque_ramp`` s, so control comes back
without a jump. The average goes on through stale and invalid ticks. An instability of these
loops grows over several of their 40-80 ms periods, so a sustained delay is what counts.

In lockstep and in the headless runner the period is the nominal one and the latency zero:
the guard never trips there, and the experiments' numbers do not depend on it.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from ethd_device.device import (
    OPERATOR_DAMPING,
    OPERATOR_MASS,
    WORKSPACE_CENTRE,
    DeviceParams,
    mass_matrix,
)
from ethd_device.five_bar import ik, jacobian

#: fraction of the bound the average must fall below before the recovery time starts
HYSTERESIS = 0.8
#: s, a latency sample is clamped to this (a missing input is infinitely old)
LATENCY_CAP = 1.0
#: weight of the loop delay the drive's report shows beyond the model (the inputs' ages), for
#: a wall rendered to the finger's avatar (the switch law): 2.2, measured (see
#: :func:`unseen_delay_weight`); 1 for a wall on the ring's avatar (the smooth law)
UNSEEN_DELAY_WEIGHT = 2.2


def unseen_delay_weight(wall_on_ring: bool) -> float:
    """
    How much the delay that only the drive's report shows counts, per kind of law.

    The guard cannot tell a late torque from a late joint state that its drive stamped when it
    sent it: both show as the same age of the applied command, and neither in the inputs'
    ages. They do not cost the same. A late joint state also places the finger wrongly: the
    estimator puts the fresh ring-relative scan on a ring pose that old, off by the ring's
    speed times the delay, and a wall rendered to the finger's avatar (the switch law) pushes
    on that error. Measured headless on fig09_switch (``delay.sensing`` 5-20 ms), that loop
    needed about 2.2 times the gain scheduling a torque delay of the same length needs (a
    weight of 1 limit-cycled at 50-82 N on the finger, 2.2 stayed within 4.6 N); the smooth
    law's wall acts on the ring's avatar, from the encoders alone, and held within its bound at
    weight 1. So the unseen part counts 2.2 times for the switch law, as if it were on the
    sensing path, and once for the smooth law. It is not enough everywhere: fig10 (finger
    radius over-estimated) still limit-cycles from 3 ms (``docs/limits.md``).

    :param wall_on_ring: the law renders its wall on the ring's avatar.
    """
    return 1.0 if wall_on_ring else UNSEEN_DELAY_WEIGHT


def delay_margin(stiffness: float, damping: float, inertia: float) -> float:
    """
    The largest pure delay a PD ``stiffness + damping s`` on ``1/(inertia s^2)`` tolerates.

    :param stiffness: K (N.m/rad or N/m), >= 0.
    :param damping: B (N.m.s/rad or N.s/m), >= 0.
    :param inertia: I (kg.m^2 or kg), > 0.
    :return: the delay margin PM / w_c, s; inf for a loop with no gain.
    """
    if stiffness <= 0.0 and damping <= 0.0:
        return math.inf
    i2 = inertia * inertia
    wc = math.sqrt((damping ** 2 + math.sqrt(damping ** 4 + 4.0 * i2 * stiffness ** 2))
                   / (2.0 * i2))
    return math.atan2(damping * wc, stiffness) / wc


@dataclass(frozen=True)
class Inertias:
    """The device's inertias the bound is computed with: joint diagonal and apparent mass."""

    joint: tuple[float, float]  # kg.m^2, diagonal of M(q)
    cartesian: float            # kg, the lightest direction of J^-T M J^-1

    @classmethod
    def at_workspace_centre(cls, device: DeviceParams | None = None) -> Inertias:
        """The inertias at the workspace centre (they vary by a few % over the workspace)."""
        dev = device or DeviceParams()
        q = ik(dev.geometry, *WORKSPACE_CENTRE)
        jac = jacobian(dev.geometry, q[0], q[1])
        m = np.array(mass_matrix(dev, q[0], q[1], jac)).reshape(2, 2)
        j_inv = np.linalg.inv(np.array(jac).reshape(2, 2))
        lam = j_inv.T @ m @ j_inv
        return cls((float(m[0, 0]), float(m[1, 1])), float(np.linalg.eigvalsh(lam)[0]))


def loop_delay_bound(k_t: tuple[float, float], b_t: tuple[float, float],
                     k_e: tuple[float, float], b_e: tuple[float, float],
                     inertias: Inertias, wall_on_ring: bool = False) -> float:
    """
    The smallest delay margin of the controller's loops (tracking per joint, the wall).

    The wall loop includes the operator's hand (:data:`~ethd_device.device.OPERATOR_MASS`,
    :data:`~ethd_device.device.OPERATOR_DAMPING`) when the wall force is rendered to a finger
    (the switch law's finger avatar); on the ring alone when it acts on the ring's avatar (the
    smooth law: the ring meets the wall before the finger is on it).

    :return: s.
    """
    hand_m, hand_b = (0.0, 0.0) if wall_on_ring else (OPERATOR_MASS, OPERATOR_DAMPING)
    return min(delay_margin(k_t[0], b_t[0], inertias.joint[0]),
               delay_margin(k_t[1], b_t[1], inertias.joint[1]),
               delay_margin(max(k_e), max(b_e) + hand_b, inertias.cartesian + hand_m))


class GuardVerdict(NamedTuple):
    """What the guard allows this tick (a tuple: one is made every tick)."""

    scale: float        # 0: fallback (zero torque); 1: full torque; between: ramping in
    delay: float        # s, the averaged effective loop delay
    bound: float        # s, the allowed delay
    reason: str         # why the torque is held or scaled, '' when full


class TimingGuard:
    """Averages the loop's timing and decides fallback and recovery (pure, no clock)."""

    def __init__(self, bound: float, nominal_period: float, window: float = 0.5,
                 recover: float = 0.25, ramp: float = 0.1) -> None:
        """
        Start with the nominal period and no latency, not tripped, at full torque.

        :param bound: s, the allowed effective loop delay (``timing_margin`` x the margin).
        :param nominal_period: s, the control period (seeds the average).
        :param window: s, time constant of the averages.
        :param recover: s, time below ``HYSTERESIS`` x bound before torque comes back.
        :param ramp: s, time over which the torque ramps back in.
        """
        self.bound, self.window, self.recover, self.ramp = bound, window, recover, ramp
        self.nominal = nominal_period
        self._period = nominal_period
        self._latency = 0.0
        self._last_latency = 0.0          # s, L of the previous tick (its command is in force)
        self._age = 0.5 * nominal_period  # s, averaged age of the command in force
        self._fast = 1.5 * nominal_period  # s, the delay's fast-attack, quick-release measure
        self._tripped = False
        self._good_for = 0.0   # s below the hysteresis level while tripped
        self._ramp_t = ramp    # s into the ramp (>= ramp: full torque)
        self._resuming = False  # the ramp running is a resume's (the torque was zero)
        #: how much the delay only the drive's report shows counts (:func:`unseen_delay_weight`)
        self.unseen_weight = 1.0

    def configure(self, bound: float, window: float, recover: float, ramp: float) -> None:
        """New limits (a parameter change); the averages and the state are kept."""
        self.bound, self.window, self.recover, self.ramp = bound, window, recover, ramp

    def restart_ramp(self, verdict: GuardVerdict, why: str) -> GuardVerdict:
        """
        Ramp the torque in from zero again (control resumes after zero-torque ticks).

        :param verdict: this tick's verdict; a fallback (scale 0) is kept as it is.
        :param why: what the torque resumes after, for the reason.
        """
        if verdict.scale <= 0.0 or self.ramp <= 0.0:
            return verdict
        self._ramp_t = min(self._period, self.ramp)  # this tick is the ramp's first step
        self._resuming = True
        return GuardVerdict(self._ramp_t / self.ramp, verdict.delay, verdict.bound,
                            f'torque ramping in after {why}')

    @property
    def schedule_delay(self) -> float:
        """
        The delay (s) the gains are scheduled on: the average, or more after a late command.

        It rises at once with one late interval and falls back over a fifth of the window.
        """
        return max(self._fast, self.delay)

    def scheduled_scale(self, period: float) -> float:
        """
        The torque's scale this tick while the gains are scheduled through a trip.

        The trip's verdict holds the resume ramp still (zero torque); with the gains scheduled
        the torque runs, so a ramp that was running goes on from where it stood.

        :param period: s since the previous tick (NaN or <= 0: the nominal period).
        :return: the ramp's scale, advanced by ``period``; 1 when no ramp runs.
        """
        if self._ramp_t >= self.ramp:
            return 1.0
        return self._advance_ramp(period if period == period and period > 0.0 else self.nominal)

    def _advance_ramp(self, period: float) -> float:
        """Step the running ramp by ``period`` s; its scale now (1 at its end)."""
        self._ramp_t += period
        return min(self._ramp_t / self.ramp, 1.0)

    def skip_ramp(self) -> None:
        """
        No ramp-in after this recovery (the torque never went to zero: gains were scheduled).

        A resume's ramp (:meth:`restart_ramp`: the torque was zero) runs on.
        """
        if not self._resuming:
            self._ramp_t = self.ramp

    @property
    def tripped(self) -> bool:
        """The averaged delay went over the bound and has not recovered yet."""
        return self._tripped

    @property
    def delay(self) -> float:
        """s, the averaged effective loop delay: the command's average age + a nominal period."""
        return self._age + self.nominal

    def update(self, period: float, latency: float,
               applied_age: float = math.nan) -> GuardVerdict:
        """
        Take one tick's period and input latency; say how much torque is allowed.

        :param period: s since the previous tick (NaN: the nominal period, as in lockstep and
            headless; <= 0: not counted).
        :param latency: s, the trigger input's age at the tick (inf: clamped).
        :param applied_age: s, what the drive reports: the age, at this tick's sample, of the
            sample the command it applied over the last step was computed from (one period
            with no delay anywhere); NaN: not known. The larger of it and the model counts.
        """
        if period != period:
            period = self.nominal
        if math.isfinite(period) and period > 0.0:
            a = -math.expm1(-period / self.window)
            lat = LATENCY_CAP if math.isnan(latency) else min(max(latency, 0.0), LATENCY_CAP)
            # the interval that just ended: the previous tick's command, aging by the period
            age = self._last_latency + 0.5 * period
            if applied_age == applied_age:  # the drive's report: the whole loop, measured
                echo = min(applied_age, LATENCY_CAP) - 0.5 * self.nominal
                if echo > age:  # the part the model does not see, weighted
                    age = echo + (self.unseen_weight - 1.0) * (echo - age)
            self._age += a * (age - self._age)
            # the schedule's measure: up at once with a late command, down over window / 5
            sample = age + self.nominal
            self._fast = max(sample, self._fast + (-math.expm1(-5.0 * period / self.window))
                             * (self.delay - self._fast))
            self._last_latency = lat
            self._period += a * (period - self._period)
            self._latency += a * (lat - self._latency)
        else:
            period = 0.0
        delay = self.delay
        if delay > self.bound:
            self._tripped, self._good_for = True, 0.0
        elif self._tripped:
            self._good_for = self._good_for + period if delay < HYSTERESIS * self.bound else 0.0
            if self._good_for >= self.recover:
                self._tripped, self._ramp_t = False, 0.0
                self._resuming = False
        if self._tripped:
            return GuardVerdict(0.0, delay, self.bound,
                                f'loop timing: effective delay {delay * 1e3:.2f} ms over the '
                                f'bound {self.bound * 1e3:.2f} ms (period '
                                f'{self._period * 1e3:.2f} ms, input latency '
                                f'{self._latency * 1e3:.2f} ms)')
        if self._ramp_t < self.ramp:
            scale = self._advance_ramp(period)
            return GuardVerdict(scale, delay, self.bound,
                                '' if scale >= 1.0 else 'torque ramping in after a timing '
                                'fallback')
        return GuardVerdict(1.0, delay, self.bound, '')
