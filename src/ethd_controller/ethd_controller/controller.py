"""
The ETHD controller: one object running a control law chosen by name (switch, smooth, ...).

``Controller.step`` takes one tick's inputs (joint states, finger estimate, distances of the
finger's and ring's centres to the scene, input ages), checks them, computes the Jacobian, asks
the running law (:mod:`ethd_controller.control_law`; the switch law in ``law_switch.py``, the
smooth law in ``law_smooth.py``) for its tracking gain, Delta X and F_e, applies the tracking
PD (eqs 1, 2, 5) and J^T F_e (eq 8), saturates, and returns the joint torques and everything
the law computed. The mode can change between two ticks; derivative filters are re-seeded on a
change so that the change itself adds no spike.

Derivatives (the ``s`` terms): the tracking-error rate is eps_X-dot = V_f - J q-dot - dX-dot,
with V_f the Kalman velocity of the finger, q-dot the joint velocity from the drive, and
dX-dot a first-order filtered difference of eq (4)'s term; the distance rates are
d_f-dot = -n . V_f (switch law) and d_r-dot = -n_r . V_r (smooth law), with V_r the ring's
velocity estimate J q-dot-hat: the encoder angles through a deadband of +-``velocity_deadband``
(a little over half a count), differenced and low-passed at ``ring_vel_filter_hz``. In steady
contact an encoder count flips back and forth; through the drive's q-dot (a plain filtered
difference) and B_e (eq 10) that flip was a force ripple of 0.25 N at ~355 Hz (a quantisation
limit cycle); the deadband removes it and adds half a count of delay in motion. Laws get V_r
as ``LawInputs.ring_vel``; the tracking PD keeps the drive's q-dot (its joint-space damping
B_t q-dot, eq 2, which is not re-differentiated).

Tracking frame (``tracking_frame``): ``base`` (default) takes eq (5) as
eps_X = X_f/0 - X_r/0 - Delta X, the estimated finger (base frame) minus the encoders' ring
centre at 1 kHz: the ring's own motion is fed back without sensing delay. ``relative`` takes it
as the paper writes it, eps_X = -X_r/f - Delta X = X_f/r - Delta X, with X_f/r the finger
relative to the ring as the ring sensors measure it (``ControlInputs.finger_rel``: the
estimator's ring-frame estimate, Kalman-extrapolated when the estimator's ``frame`` is
``ring``), and eps_X-dot = V_f - J q-dot - dX-dot (which is the relative Kalman velocity
V_f/r when the estimator runs in the ring frame, since it reports V_f = V_f/r + J q-dot).

Derivative (``derivative``): ``estimate`` (default) takes those rates from the Kalman velocity
as above. ``difference`` (the paper profile) takes eq (2)'s s as the tick-to-tick difference of
eps_X itself and eq (6)'s as that of the finger estimate X_f/0 (d_f-dot = -n . V_f with V_f
the estimate differenced), each through a first-order low-pass at ``derivative_filter_hz``:
the derivative of the measured signals, which carries their 300 Hz steps. The filters start
from the ``estimate`` rates on the first tick and after any refused tick or change of law,
frame or derivative, so that no difference spans a gap.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace
import math
from typing import NamedTuple

from ethd_controller import laws
from ethd_controller.control_law import ControlLaw, LawInputs, get_law, law_names
from ethd_controller.force_bound import (
    FORCE_LIMIT,
    FORCE_LIMIT_RANGE,
    GAIN_RAMP,
    GainRamp,
    limit_force,
    scheduled,
)
from ethd_controller.passivity import (
    VERDICT_IDLE,
    VERDICT_INVALID,
    PassivityObserver,
)
from ethd_controller.radius_estimate import (
    RADIUS_SOURCES,
    RadiusEstimator,
    RadiusGate,
    RadiusState,
)
from ethd_controller.timing_guard import (
    GuardVerdict,
    Inertias,
    TimingGuard,
    loop_delay_bound,
    unseen_delay_weight,
)
from ethd_device.device import (
    CONTROL_RATE,
    FINGER_MARGIN,
    JOINT_RANGE,
    MAX_SPEED,
    RING_RADIUS,
    UNIT_TOLERANCE,
    WORKSPACE_X,
    WORKSPACE_Y,
    DeviceParams,
)
from ethd_device.errors import ConfigError, KinematicsError
from ethd_device.five_bar import FiveBarGeometry, fk_jacobian

#: the laws registered at import (the built-ins and every ``law_*`` module); ``mode`` is checked
#: against the live registry, so a law registered later is accepted too
MODES = law_names()
#: frames of eq (5)'s tracking error (see the module docstring)
TRACKING_FRAMES = ('base', 'relative')
#: how the laws take the "s" of eqs (2) and (6) (see the module docstring)
DERIVATIVES = ('estimate', 'difference')
STATUS_OK, STATUS_STALE, STATUS_INVALID, STATUS_TIMING = 0, 1, 2, 3
#: m, how far beyond the workspace (``ethd_device.device.WORKSPACE_X`` / ``WORKSPACE_Y``) the
#: ring may be before its pose is refused: the joint range alone admits poses the device
#: is not used in (a pushed or dragged ring, joint readings that are consistent but wrong)
WORKSPACE_MARGIN = 0.02
#: m, slack of the jump check on top of MAX_SPEED x the time between two joint states (a few
#: encoder counts at the distal link's length are 0.1 mm)
JUMP_SLACK = 0.001
#: s, how long the ring's pose must be continuous again after a jump before torque resumes
#: (then through the torque ramp: the refusal is longer than RESUME_RAMP_AFTER)
JUMP_HOLD = 0.05
#: s of zero torque in a row after which control resumes through the torque ramp: the device
#: may have drifted by then (a tick or two of a refused input cannot move it noticeably)
RESUME_RAMP_AFTER = 0.01
#: m/s, how fast a virtual surface re-anchored at resumption returns to where it is. After a
#: zero-torque spell (RESUME_RAMP_AFTER or longer) the operator may have pushed the ring deep
#: into a virtual wall; its whole force on that depth, even ramped in and held to
#: ``force_limit``, drives the ring back out against the finger (measured in the fault soak:
#: 20 mm in, 17-21 N of F_e asked, 11 N on the finger). Instead the surfaces move to the
#: deepest avatar's periphery and return at this speed: F_e grows at K_e x this (20 N/s with
#: the paper's K_e), a wall pushing back slowly, as a god-object does.
REANCHOR_SPEED = 0.02
STATUS_WORDS = {STATUS_STALE: 'stale input', STATUS_INVALID: 'invalid input',
                STATUS_TIMING: 'a timing fallback'}
#: s, how far in the future an input's stamp may be (clock skew between processes); beyond it
#: the input is refused (STATUS_INVALID): a stamp ahead of the clock would defeat the watchdog
SKEW_TOLERANCE = 1e-3
#: s, a measurement age below -AGE_EPSILON is refused: one nanosecond (the stamps' resolution)
#: absorbs the rounding of ages computed in float seconds
AGE_EPSILON = 1e-9
#: N.m, the most the device's joints can take (its peak torque)
TORQUE_MAX = DeviceParams().torque_limit
#: m, the controller's model of the ring's inner radius: within +-50 % of the device's ring
RING_RADIUS_RANGE = (0.5 * RING_RADIUS, 1.5 * RING_RADIUS)
#: m, finger radii the laws may assume: a finger larger than the ring cannot be in it
FINGER_RADIUS_RANGE = (0.001, RING_RADIUS)
#: m, largest fit residual the radius gate may accept
RADIUS_RESIDUAL_RANGE = (1e-6, 0.005)
#: N.s/m, range of the passivity controller's damping limit
PASSIVITY_DAMPING_RANGE = (0.0, 1000.0)


@dataclass(frozen=True)
class ControllerParams:
    """Gains and constants of the laws (paper defaults), SI units."""

    mode: str = 'switch'
    k_t: tuple[float, float] = (20.0, 15.0)     # N.m/rad
    b_t: tuple[float, float] = (0.65, 0.3)      # N.m.s/rad
    k_e: tuple[float, float] = (1000.0, 1000.0)  # N/m
    b_e: tuple[float, float] = (10.0, 10.0)     # N.s/m
    alpha: float = 100.0                        # 1/N, switch sharpness (eq 3)
    ring_radius: float = RING_RADIUS            # m, R_r
    finger_radius: float = 0.0075               # m, R_f used by the switch law
    finger_radius_max: float = 0.011            # m, R_f,max of the smooth law
    beta_floor: float = 0.01                    # eq (9)'s floor
    torque_limit: float = DeviceParams().torque_limit  # N.m, each joint
    dt: float = 1.0 / CONTROL_RATE              # s
    dx_filter_hz: float = 50.0                  # Hz, cutoff of the dX-dot filter
    ring_vel_filter_hz: float = 150.0           # Hz, cutoff of the ring-velocity estimate
    velocity_deadband: float = 1e-4             # rad, encoder deadband of that estimate
    stale_timeout: float = 0.02                 # s, max age of joint/contact/finger messages
    measurement_timeout: float = 0.05           # s, max age of the last proximity measurement
    timing_margin: float = 0.7                  # fraction of the loops' delay margin allowed
    timing_window: float = 0.5                  # s, averaging time of period and latency
    timing_recover: float = 0.25                # s in bound before torque comes back
    torque_ramp: float = 0.1                    # s, torque ramp after a timing fallback
    tracking_frame: str = 'base'                # eq (5): 'base' or 'relative' (the paper's)
    derivative: str = 'estimate'                # eqs (2), (6): 'estimate' or 'difference'
    derivative_filter_hz: float = 1000.0        # Hz, cut-off of the differences' low-pass
    finger_radius_source: str = 'fixed'         # R_f of the switch law: 'fixed' or 'estimated'
    radius_min_sensors: int = 8                 # the radius gate: fewest sensors in the fit
    radius_max_residual: float = 3e-4           # m, the radius gate: largest RMS fit residual
    radius_filter_tau: float = 0.05             # s, low-pass of the radius estimate
    radius_confidence: float = 0.9              # confidence needed to use the estimate
    passivity_control: bool = False             # Hannaford-Ryu passivity controller on
    passivity_damping_max: float = 20.0         # N.s/m, its damping limit
    force_limit: float = FORCE_LIMIT            # N, largest |J^-T tau| (force_bound)
    gain_schedule_max: float = 6.0              # delay / bound up to which gains are scheduled
    gain_ramp: float = GAIN_RAMP                # s, run-time gain changes ramp in over this

    def validated(self) -> ControllerParams:
        """
        Check every value; return self.

        :raises ConfigError: naming the first bad value.
        """
        modes = law_names()
        if self.mode not in modes:
            raise ConfigError(f"control_mode: must be one of {list(modes)}, got '{self.mode}'")
        for name in ('k_t', 'b_t', 'k_e', 'b_e'):
            v = getattr(self, name)
            if len(v) != 2 or not all(math.isfinite(x) and x >= 0 for x in v):
                raise ConfigError(f'{name}: expected two finite numbers >= 0, got {v}')
        positive = ('alpha', 'ring_radius', 'finger_radius', 'finger_radius_max', 'torque_limit',
                    'dt', 'dx_filter_hz', 'ring_vel_filter_hz', 'derivative_filter_hz',
                    'stale_timeout',
                    'measurement_timeout', 'timing_margin', 'timing_window')
        for name in positive:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f'{name}: expected a finite number > 0, got {v!r}')
        for name in ('velocity_deadband', 'timing_recover', 'torque_ramp'):
            w = getattr(self, name)
            if not (isinstance(w, (int, float)) and math.isfinite(w) and w >= 0):
                raise ConfigError(f'{name}: expected a finite number >= 0, got {w!r}')
        if self.timing_margin > 4.0:
            raise ConfigError(f'timing_margin: at most 4 (4x the modelled delay margin), got '
                              f'{self.timing_margin}')
        if not 0.0 < self.beta_floor <= 1.0:
            raise ConfigError(f'beta_floor: expected 0 < value <= 1, got {self.beta_floor}')
        if self.finger_radius >= self.ring_radius:
            raise ConfigError('finger_radius: must be smaller than ring_radius')
        if self.finger_radius_max > self.ring_radius:
            raise ConfigError('finger_radius_max: must not exceed ring_radius')
        if self.tracking_frame not in TRACKING_FRAMES:
            raise ConfigError(f'tracking_frame: must be one of {list(TRACKING_FRAMES)}, got '
                              f"'{self.tracking_frame}'")
        if self.derivative not in DERIVATIVES:
            raise ConfigError(f'derivative: must be one of {list(DERIVATIVES)}, got '
                              f"'{self.derivative}'")
        if self.finger_radius_source not in RADIUS_SOURCES:
            raise ConfigError(f'finger_radius_source: must be one of {list(RADIUS_SOURCES)}, '
                              f"got '{self.finger_radius_source}'")
        m = self.radius_min_sensors
        if isinstance(m, bool) or not isinstance(m, int) or not 3 <= m <= 64:
            raise ConfigError(f'radius_min_sensors: expected an integer in [3, 64], got {m!r}')
        checks = (('radius_max_residual', RADIUS_RESIDUAL_RANGE, False),
                  ('radius_filter_tau', (1e-4, 10.0), False),
                  ('radius_confidence', (0.0, 1.0), True),
                  ('passivity_damping_max', PASSIVITY_DAMPING_RANGE, False),
                  ('force_limit', FORCE_LIMIT_RANGE, False),
                  ('gain_schedule_max', (1.0, 10.0), False),
                  ('gain_ramp', (0.0, 10.0), False))
        for name, (lo, hi), open_lo in checks:
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) \
                and (lo < v if open_lo else lo <= v) and v <= hi
            if not ok:
                raise ConfigError(f"{name}: expected a number in {'(' if open_lo else '['}"
                                  f'{lo:g}, {hi:g}], got {v!r}')
        if not isinstance(self.passivity_control, bool):
            raise ConfigError(f'passivity_control: expected true or false, got '
                              f'{self.passivity_control!r}')
        get_law(self.mode)().check(self)
        return self

    def radius_gate(self) -> RadiusGate:
        """The radius estimate's settings (:mod:`ethd_controller.radius_estimate`)."""
        return RadiusGate(min_sensors=self.radius_min_sensors,
                          max_residual=self.radius_max_residual,
                          filter_tau=self.radius_filter_tau, confident=self.radius_confidence,
                          radius_range=(FINGER_RADIUS_RANGE[0],
                                        min(FINGER_RADIUS_RANGE[1], self.ring_radius)))


#: commands kept to find the one the drive applied (0.2 s at 1 kHz: beyond, the guard has
#: long tripped on the model's delay anyway)
SENT_HISTORY = 200


class ControlInputs(NamedTuple):
    """One tick's inputs."""

    q: tuple[float, float]          # rad, joint angles (encoders)
    dq: tuple[float, float]         # rad/s, joint velocities
    finger: tuple[float, float]     # m, X_f/0 estimated
    finger_vel: tuple[float, float]  # m/s
    d_finger_center: float          # m, signed distance of the finger centre to the scene
    n_finger: tuple[float, float]   # unit, into the object, for the finger
    d_ring_center: float            # m, signed distance of the ring centre to the scene
    n_ring: tuple[float, float]     # unit, into the object, for the ring
    joint_age: float = 0.0          # s, age of the joint state
    finger_age: float = 0.0         # s, age of the finger message
    contact_age: float = 0.0        # s, age of the contact message
    measurement_age: float = 0.0    # s, age of the last proximity measurement
    finger_rel: tuple[float, float] = (math.nan, math.nan)  # m, X_f/r (tracking_frame relative)
    period: float = math.nan        # s since the previous tick (wall clock); NaN: nominal
    finger_radius: float = math.nan  # m, the finger message's radius (circle fit; NaN: none)
    finger_sensors: int = 0         # its sensors_used
    finger_residual: float = math.nan  # m, its fit_residual (NaN: none)
    fault: str = ''                 # why an input was refused before it got here ('': none)
    stamp: float = math.nan         # s, the joint state's sample time (NaN: not known)
    applied: tuple[float, float] = (math.nan, math.nan)  # N.m, what the drive applied last step


class ControlOutput(NamedTuple):
    """One tick's outputs."""

    torque: tuple[float, float]     # N.m, saturated
    status: int
    reason: str
    mode: str
    beta: float                     # NaN in switch mode
    switch_gain: float              # NaN in smooth mode
    d_finger: float                 # m, d_f/e used by the law
    d_ring: float                   # m
    delta_x: tuple[float, float]    # m
    tracking_force: tuple[float, float]  # N, J^-T (gain * tau_t)
    env_force: tuple[float, float]  # N
    ring: tuple[float, float]       # m, X_r/0
    finger: tuple[float, float]     # m, X_f/0
    saturated: bool
    loop_delay: float = math.nan    # s, the timing guard's averaged effective loop delay
    delay_bound: float = math.nan   # s, the delay it allows
    finger_radius_used: float = math.nan  # m, the R_f the switch law used
    radius_estimate: float = math.nan     # m, the filtered radius estimate (NaN: none yet)
    radius_confidence: float = math.nan   # [0, 1]
    radius_weight: float = math.nan       # [0, 1], share of the estimate in R_f used
    radius_status: str = ''               # why the estimate is not (fully) in use, or ''
    port_power: float = math.nan          # W, -F . V_r: the operator's power into the device
    port_energy: float = math.nan         # J, the observer's energy of the contact episode
    passivity: int = VERDICT_IDLE         # the observer's verdict (passivity.VERDICT_*)
    passivity_damping: float = 0.0        # N.s/m, the passivity controller's alpha
    passivity_reason: str = ''            # why the observer's verdict is invalid


def _finite(*values: float) -> bool:
    return all(map(math.isfinite, values))


def _implausible(inp: ControlInputs, ring: tuple[float, float],
                 ring_vel: tuple[float, float], ring_radius: float) -> str:
    """
    Why finite inputs are not something the device can produce, or ''.

    Each test computes its value once; the reason's text is built only when it fails (this
    runs every tick).
    """
    hypot = math.hypot
    v = hypot(ring_vel[0], ring_vel[1])
    if v > MAX_SPEED:
        return f'ring speed {v:.3g} m/s above {MAX_SPEED} m/s'
    v = hypot(inp.finger_vel[0], inp.finger_vel[1])
    if v > MAX_SPEED:
        return f'finger speed {v:.3g} m/s above {MAX_SPEED} m/s'
    off = hypot(inp.finger[0] - ring[0], inp.finger[1] - ring[1])
    if off > ring_radius + FINGER_MARGIN:
        return f'finger {off:.3g} m from the ring centre (ring radius {ring_radius} m)'
    norm = hypot(inp.n_finger[0], inp.n_finger[1])
    if norm != 0.0 and abs(norm - 1.0) > UNIT_TOLERANCE:
        return f'finger normal not unit (|n| = {norm:.6g})'
    norm = hypot(inp.n_ring[0], inp.n_ring[1])
    if norm != 0.0 and abs(norm - 1.0) > UNIT_TOLERANCE:
        return f'ring normal not unit (|n| = {norm:.6g})'
    if inp.d_finger_center == -math.inf:
        return 'finger centre distance is -inf'
    if inp.d_ring_center == -math.inf:
        return 'ring centre distance is -inf'
    return ''


def _radius_idle(p: ControllerParams) -> RadiusState:
    """The radius state before the first tick (``fixed``: the estimate is not computed)."""
    why = 'no radius sample yet' if p.finger_radius_source == 'estimated' else \
        'not estimated (finger_radius_source fixed)'
    return RadiusState(math.nan, 0.0, 0.0, p.finger_radius, False, why)


class Controller:
    """The controller: input checks, tracking PD, the running law, torque saturation."""

    def __init__(self, params: ControllerParams | None = None,
                 geometry: FiveBarGeometry | None = None) -> None:
        """Create a controller; parameters are validated."""
        self.params = (params or ControllerParams()).validated()
        self.geometry = geometry or DeviceParams().geometry
        self._law: ControlLaw = get_law(self.params.mode)()
        self._dx_prev: tuple[float, float] | None = None
        self._dx_dot = (0.0, 0.0)
        # derivative 'difference': last tick's eps_X, X_f/0 and their filtered differences;
        # None re-seeds them from the estimate (no spike)
        self._diff_prev: tuple[tuple[float, float], ...] | None = None
        self._q_band: tuple[float, float] | None = None
        self._dq_est = (0.0, 0.0)
        self._inertias = Inertias.at_workspace_centre(DeviceParams(geometry=self.geometry))
        p = self.params
        self._radius = RadiusEstimator(p.radius_gate(), p.dt)
        self._radius_state = _radius_idle(p)
        self._pressed = False
        self._observer = PassivityObserver(p.dt, p.passivity_control,
                                           p.passivity_damping_max)
        self._guard = TimingGuard(self._delay_bound(p), p.dt, p.timing_window,
                                  p.timing_recover, p.torque_ramp)
        self._guard.unseen_weight = unseen_delay_weight(type(self._law).wall_on_ring)
        # (sample time, torque) of the recent commands: which one the drive applied tells the
        # whole loop's delay (:meth:`applied_age`)
        self._sent: deque[tuple[float, tuple[float, float]]] = deque(maxlen=SENT_HISTORY)
        self._ramp = GainRamp()
        self._scheduling = False  # the last tick ran with gains scheduled on the loop's delay
        self._ramped = self.params  # the parameters of the last tick, gains ramped in
        self._in_use = self.params  # and as it ran with them (scheduled on the loop's delay)
        self._resume: int | None = None  # status of the last tick if it was not OK
        # (sample time, ring position) of the last joint state, and the time until which a
        # jump of the ring's pose keeps the torque refused
        self._last_ring: tuple[float, tuple[float, float]] | None = None
        self._jump_until = -math.inf
        self._jump_reason = ''
        self._zero_ticks = 0  # zero-torque ticks in a row before it
        self._anchor = 0.0  # m, how far the surfaces stand off since a resumption (>= 0)

    def _delay_bound(self, p: ControllerParams) -> float:
        return p.timing_margin * loop_delay_bound(p.k_t, p.b_t, p.k_e, p.b_e, self._inertias,
                                                  type(self._law).wall_on_ring)

    def applied_age(self, inp: ControlInputs) -> float:
        """
        Seconds from the sample the applied command was computed from to this tick's sample.

        The drive reports the torque it applied over the last step (the joint state's effort);
        the newest recent command equal to it is the one (the values travel exactly). With no
        delay anywhere it is one period; a late or lost command, a slow controller or a
        delayed joint state all add to it. NaN when the report or the stamp is missing, the
        torque is zero (sent on every refused tick: which one is not known) or no recent
        command matches.
        """
        applied = inp.applied
        if not (inp.stamp == inp.stamp and applied[0] == applied[0]
                and applied[1] == applied[1]):
            return math.nan
        if applied == (0.0, 0.0):  # zero torque tells nothing: the controller sends it often
            return math.nan
        for stamp, torque in reversed(self._sent):
            if torque == applied:
                return inp.stamp - stamp
        return math.nan

    @property
    def delay_bound(self) -> float:
        """s, the effective loop delay the timing guard allows with the running gains."""
        return self._guard.bound

    @property
    def mode(self) -> str:
        """The running law."""
        return self.params.mode

    def set_params(self, **changes: object) -> None:
        """
        Change parameters atomically: all valid, or nothing changes.

        :raises ConfigError: naming the bad value; the old parameters stay.
        """
        new = replace(self.params, **changes).validated()
        law = get_law(new.mode)() if new.mode != self.params.mode else self._law
        if new.mode != self.params.mode:
            self._dx_prev = None  # re-seed the dX-dot filter: no spike from the change
            self._q_band = None  # and the ring-velocity estimate
        if (new.mode, new.tracking_frame, new.derivative) != \
                (self.params.mode, self.params.tracking_frame, self.params.derivative):
            self._diff_prev = None  # and the differences
        was = self.params.finger_radius_source
        self._ramp.start(self._ramped, new, new.gain_ramp, new.dt)
        self.params, self._law = new, law
        self._radius.configure(new.radius_gate(), new.dt)
        if new.finger_radius_source != was:  # the estimate runs only while in use
            self._radius = RadiusEstimator(new.radius_gate(), new.dt)
            self._radius_state = _radius_idle(new)
        self._observer.configure(new.dt, new.passivity_control,
                                 new.passivity_damping_max)
        self._guard.configure(self._delay_bound(new), new.timing_window, new.timing_recover,
                              new.torque_ramp)
        self._guard.unseen_weight = unseen_delay_weight(type(law).wall_on_ring)

    def _zero(self, status: int, reason: str, ring: tuple[float, float],
              finger: tuple[float, float]) -> ControlOutput:
        self._dx_prev = None
        self._q_band = None
        self._diff_prev = None
        self._observer.reset()
        self._pressed = False
        nan = math.nan
        rs = self._radius_state
        return ControlOutput((0.0, 0.0), status, reason, self.params.mode, nan, nan, nan, nan,
                             (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), ring, finger, False,
                             self._guard.delay, self._guard.bound, self._rf_used(),
                             rs.estimate, rs.confidence, rs.weight, rs.reason, nan, 0.0)

    def _after_long_spell(self) -> bool:
        """Whether the ticks before gave zero torque for RESUME_RAMP_AFTER s or longer."""
        return self._zero_ticks * self.params.dt >= RESUME_RAMP_AFTER

    def _rf_used(self) -> float:
        p = self.params
        return self._radius_state.used if p.finger_radius_source == 'estimated' \
            else p.finger_radius

    def hold(self, status: int, reason: str) -> ControlOutput:
        """
        Zero torque for a reason found outside the tick's inputs (e.g. a second publisher).

        The filters are re-seeded as after any refused tick.
        """
        nan2 = (math.nan, math.nan)
        self._resume = status  # ramp in when control resumes
        self._zero_ticks += 1
        if self._sent:  # what goes out instead of the tick's command
            self._sent[-1] = (self._sent[-1][0], (0.0, 0.0))
        return self._zero(status, reason, nan2, nan2)

    def step(self, inp: ControlInputs) -> ControlOutput:
        """
        Compute one tick's torques.

        The timing guard (:mod:`ethd_controller.timing_guard`) sees every tick's period and
        joint-state age first; when the inputs are fresh and valid but the loop's averaged
        delay is past its bound, the torque is zero (STATUS_TIMING), and after a recovery it
        ramps back in. So does the torque after any zero-torque tick (stale, invalid): the
        device may have drifted meanwhile (e.g. the ring into a virtual wall, whose whole force
        would otherwise come at once), so control resumes over ``torque_ramp`` s.
        """
        out = self._guarded(inp)
        self._sent.append((inp.stamp, out.torque))
        return out

    def _guarded(self, inp: ControlInputs) -> ControlOutput:
        verdict = self._guard.update(inp.period, inp.joint_age, self.applied_age(inp))
        self._ramped = self._in_use = self._ramp.apply(self.params)
        self._ramp.tick()
        g = self._guard
        r = g.schedule_delay / g.bound
        top = self.params.gain_schedule_max
        was_scheduled, self._scheduling = self._scheduling, False
        if top > 1.0 and r <= top and (r > 1.0 or g.tripped):
            # late, but within the schedule: gains scaled so that the margin covers the delay
            self._in_use = scheduled(self._in_use, max(r, 1.0))
            self._scheduling = True
            # a resume ramp that runs goes on (the torque came back from zero): scheduled
            # gains are no reason to put the whole force back at once
            scale = verdict.scale if verdict.scale > 0.0 else g.scheduled_scale(inp.period)
            why = [] if r <= 1.0 else [
                f'gains scheduled for a loop delay of {g.schedule_delay * 1e3:.2f} ms (bound '
                f'{g.bound * 1e3:.2f} ms): K / {r * r:.2f}, B / {r:.2f}']
            if scale < 1.0:
                why.append('torque ramping in')
            verdict = GuardVerdict(scale, verdict.delay, verdict.bound, '; '.join(why))
        elif was_scheduled and 0.0 < verdict.scale < 1.0:  # recovered while scheduled: the
            g.skip_ramp()                                 # torque never went to zero
            verdict = verdict._replace(scale=1.0, reason='')
        elif verdict.scale <= 0.0:
            verdict = verdict._replace(reason=(
                f"{verdict.reason}; the delay is {r:.2f}x the bound, past the gain schedule's "
                f'{self.params.gain_schedule_max:g}x'))
        out = self._step(inp)
        if out.status != STATUS_OK:
            self._resume = out.status
            self._zero_ticks += 1
            return out
        if self._resume is not None:  # the first OK tick after zero torque
            if self._after_long_spell():  # ramp in, no jump
                verdict = self._guard.restart_ramp(
                    verdict, f'zero torque ({STATUS_WORDS.get(self._resume, self._resume)})')
            self._resume, self._zero_ticks = None, 0
        reason = '; '.join(r for r in (verdict.reason, out.reason) if r)
        if verdict.scale >= 1.0:
            return out._replace(reason=reason) if reason != out.reason else out
        if verdict.scale <= 0.0:
            self._resume = STATUS_TIMING  # the torque ramps back in when control resumes
            self._zero_ticks += 1
            return self._zero(STATUS_TIMING, verdict.reason, out.ring, out.finger)
        k = verdict.scale
        return out._replace(torque=(k * out.torque[0], k * out.torque[1]),
                            tracking_force=(k * out.tracking_force[0], k * out.tracking_force[1]),
                            env_force=(k * out.env_force[0], k * out.env_force[1]),
                            reason=reason)

    def _pose_fault(self, ring: tuple[float, float], stamp: float) -> str:
        """
        Why the ring's pose from the encoders is refused, or ''.

        Outside the workspace by more than :data:`WORKSPACE_MARGIN`; or a jump: farther from
        the last joint state's pose than :data:`~ethd_device.device.MAX_SPEED` allows in the
        time between their samples (plus :data:`JUMP_SLACK`). A jump keeps the torque refused
        until the pose has been continuous for :data:`JUMP_HOLD` s; torque then ramps back in.
        Each joint state's pose is remembered, refused or not: the pose after a real jump
        (a device moved while the controller was off) is the reference of the next one.
        """
        x, y = ring
        last, self._last_ring = self._last_ring, (stamp, ring)
        if last is not None and stamp == stamp and stamp > last[0]:
            step = math.hypot(x - last[1][0], y - last[1][1])
            if step > MAX_SPEED * (stamp - last[0]) + JUMP_SLACK:
                self._jump_until = stamp + JUMP_HOLD
                self._jump_reason = (
                    f"the ring's pose jumped {step * 1e3:.3g} mm in "
                    f'{(stamp - last[0]) * 1e3:.3g} ms (at most {MAX_SPEED} m/s): joint '
                    'states from another device, joints swapped or an encoder fault?')
        if stamp < self._jump_until:
            return f'{self._jump_reason} (refused until continuous for {JUMP_HOLD * 1e3:g} ms)'
        m = WORKSPACE_MARGIN
        if not (WORKSPACE_X[0] - m <= x <= WORKSPACE_X[1] + m
                and WORKSPACE_Y[0] - m <= y <= WORKSPACE_Y[1] + m):
            return (f'ring at ({x:.4g}, {y:.4g}) m, outside the workspace x {WORKSPACE_X}, '
                    f'y {WORKSPACE_Y} m by more than {m} m')
        return ''

    def _age_fault(self, inp: ControlInputs) -> tuple[ControlOutput | None, list[str]]:
        """
        The inputs' ages checked: a refusal (or None) and the stale inputs' names.

        Called only when the one-line check in :meth:`_step` failed (the rare path).
        """
        p = self.params
        nan2 = (math.nan, math.nan)
        ages = (('joint_states', inp.joint_age), ('finger', inp.finger_age),
                ('contact', inp.contact_age), ('proximity measurement', inp.measurement_age))
        future = [name for name, age in ages[:3] if age < -SKEW_TOLERANCE]
        if future:
            return self._zero(STATUS_INVALID, 'stamp in the future: ' + ', '.join(future),
                              nan2, inp.finger), []
        if inp.measurement_age < -AGE_EPSILON or any(math.isnan(age) for _, age in ages):
            return self._zero(STATUS_INVALID, 'measurement age negative, or an input age NaN',
                              nan2, inp.finger), []
        stale = [name for name, age, lim in (
            ('joint_states', inp.joint_age, p.stale_timeout),
            ('finger', inp.finger_age, p.stale_timeout),
            ('contact', inp.contact_age, p.stale_timeout),
            ('proximity measurement', inp.measurement_age, p.measurement_timeout))
            if not (age <= lim)]
        if stale and stale[0] == 'joint_states':
            return self._zero(STATUS_STALE, 'stale or missing: ' + ', '.join(stale), nan2,
                              inp.finger), stale
        return None, stale

    def _bounded(self, jac: tuple[float, float, float, float],
                 raw: tuple[float, float]) -> tuple[float, float]:
        """``raw`` within the Cartesian force limit, then each joint's torque limit."""
        p = self.params
        tau, _ = limit_force(jac, raw, p.force_limit)
        lim = p.torque_limit
        return (min(max(tau[0], -lim), lim), min(max(tau[1], -lim), lim))

    def _step(self, inp: ControlInputs) -> ControlOutput:
        p = self._in_use
        nan2 = (math.nan, math.nan)
        # every age in [-tolerance, limit] (a NaN fails both): nothing refused, nothing stale
        s_lim, skew = p.stale_timeout, -SKEW_TOLERANCE
        stale: list[str] = []
        if not (skew <= inp.joint_age <= s_lim and skew <= inp.finger_age <= s_lim
                and skew <= inp.contact_age <= s_lim
                and -AGE_EPSILON <= inp.measurement_age <= p.measurement_timeout):
            refused, stale = self._age_fault(inp)
            if refused is not None:
                return refused
        if inp.fault:
            return self._zero(STATUS_INVALID, inp.fault, nan2, nan2)
        if not _finite(*inp.q, *inp.dq):
            return self._zero(STATUS_INVALID, 'joint state holds NaN/inf', nan2, nan2)
        lo, hi = JOINT_RANGE
        if not (lo <= inp.q[0] <= hi and lo <= inp.q[1] <= hi):
            return self._zero(STATUS_INVALID, f'joint angles ({inp.q[0]:.4g}, {inp.q[1]:.4g}) '
                              f'rad outside the joint range [{lo}, {hi:.4g}]', nan2, nan2)
        try:
            ring, jac = fk_jacobian(self.geometry, inp.q[0], inp.q[1])
        except KinematicsError as exc:
            return self._zero(STATUS_INVALID, str(exc), nan2, nan2)
        reason = self._pose_fault(ring, inp.stamp)
        if reason:
            return self._zero(STATUS_INVALID, reason, ring, inp.finger)
        if stale:
            return self._zero(STATUS_STALE, 'stale or missing: ' + ', '.join(stale), ring,
                              inp.finger)
        if not _finite(*inp.finger, *inp.finger_vel, *inp.n_finger, *inp.n_ring):
            return self._zero(STATUS_INVALID, 'finger estimate or normal holds NaN/inf', ring,
                              inp.finger)
        relative = p.tracking_frame == 'relative'
        if relative and not _finite(*inp.finger_rel):
            return self._zero(STATUS_INVALID, 'finger relative to the ring holds NaN/inf', ring,
                              inp.finger)
        ring_vel = (jac[0] * inp.dq[0] + jac[1] * inp.dq[1],
                    jac[2] * inp.dq[0] + jac[3] * inp.dq[1])
        reason = _implausible(inp, ring, ring_vel, p.ring_radius)
        if reason:
            return self._zero(STATUS_INVALID, reason, ring, inp.finger)
        # NaN or +inf distances mean "no object": free space (-inf was refused above).
        d_fc = inp.d_finger_center if math.isfinite(inp.d_finger_center) else math.inf
        d_rc = inp.d_ring_center if math.isfinite(inp.d_ring_center) else math.inf
        # the law-specific part: tracking gain, Delta X, F_e, reported distances and gains
        v_r = self._ring_velocity(inp.q, inp.dq, jac)
        rs = self._update_radius(inp) if p.finger_radius_source == 'estimated' \
            else self._radius_state
        r_f = self._rf_used()
        diff = p.derivative == 'difference'
        prev = self._diff_prev if diff else None
        v_f = inp.finger_vel
        if prev is not None:  # eq (6)'s B_e s: d_f-dot = -n . V_f, V_f differenced
            a = p.dt / (p.dt + 1.0 / (2.0 * math.pi * p.derivative_filter_hz))
            v_f = (prev[3][0] + a * ((inp.finger[0] - prev[1][0]) / p.dt - prev[3][0]),
                   prev[3][1] + a * ((inp.finger[1] - prev[1][1]) / p.dt - prev[3][1]))
        d_fc, d_rc, anchored = self._reanchored(d_fc, d_rc, r_f, p)
        dec = self._law.compute(p, LawInputs(ring, v_r, inp.finger, v_f, d_fc,
                                             inp.n_finger, d_rc, inp.n_ring, r_f))
        gain, dx, fe = dec.gain, dec.delta_x, dec.env_force
        dx_dot = self._filter_dx(dx)
        e_x = laws.tracking_error_relative(inp.finger_rel, dx) if relative else \
            laws.tracking_error(ring, inp.finger, dx)
        if prev is None:
            e_x_dot = (inp.finger_vel[0] - ring_vel[0] - dx_dot[0],
                       inp.finger_vel[1] - ring_vel[1] - dx_dot[1])
        else:  # eq (2)'s B_t s: the error differenced
            e_x_dot = (prev[2][0] + a * ((e_x[0] - prev[0][0]) / p.dt - prev[2][0]),
                       prev[2][1] + a * ((e_x[1] - prev[0][1]) / p.dt - prev[2][1]))
        if diff:
            self._diff_prev = (e_x, inp.finger, e_x_dot, v_f)
        tau_t = laws.pd_torque(p.k_t, p.b_t, laws.solve2(jac, e_x), laws.solve2(jac, e_x_dot))
        tau_t = (gain * tau_t[0], gain * tau_t[1])
        tau_e = laws.transpose_mul(jac, fe)
        raw = (tau_t[0] + tau_e[0], tau_t[1] + tau_e[1])
        tau = self._bounded(jac, raw)
        if not _finite(*tau):
            return self._zero(STATUS_INVALID, 'torque computed NaN/inf', ring, inp.finger)
        # the passivity observer on the port: the device's force J^-T tau and V_r
        in_contact = fe[0] != 0.0 or fe[1] != 0.0
        self._pressed = in_contact
        ps = self._observer.step(laws.transpose_solve(jac, tau), v_r, in_contact)
        if ps.damping > 0.0:  # the passivity controller: F_pc = -alpha V_r through J^T
            tau_pc = laws.transpose_mul(jac, ps.force)
            raw = (raw[0] + tau_pc[0], raw[1] + tau_pc[1])
            tau = self._bounded(jac, raw)
            if not _finite(*tau):  # cannot happen with a finite alpha; never a wrong force
                return self._zero(STATUS_INVALID, 'torque computed NaN/inf', ring, inp.finger)
        if ps.verdict == VERDICT_INVALID:
            self._observer.reset()
        f_t = laws.transpose_solve(jac, tau_t)
        why = '' if anchored <= 0.0 else (
            f'surfaces re-anchored {anchored * 1e3:.1f} mm after zero torque, returning at '
            f'{REANCHOR_SPEED * 1e3:g} mm/s')
        return ControlOutput(tau, STATUS_OK, why, p.mode, dec.beta, dec.switch_gain,
                             dec.d_finger, dec.d_ring, dx, f_t, fe, ring, inp.finger, tau != raw,
                             self._guard.delay, self._guard.bound, r_f, rs.estimate,
                             rs.confidence, rs.weight, rs.reason, ps.power, ps.energy,
                             ps.verdict, ps.damping, ps.reason)

    def _reanchored(self, d_fc: float, d_rc: float, r_f: float, p: ControllerParams
                    ) -> tuple[float, float, float]:
        """
        The centre distances with the surfaces re-anchored after a zero-torque spell.

        On the first ticks after zero torque for RESUME_RAMP_AFTER or longer (and while such a
        spell lasts), the surfaces stand off by the depth the wall's avatar (the ring's for a law
        with ``wall_on_ring``, else the finger's) has sunk into them, so that F_e starts from
        zero; each OK tick after, the stand-off shrinks by REANCHOR_SPEED x dt. Nothing changes
        while the avatar is outside every surface.

        :param r_f: m, the finger radius the law uses this tick.
        :return: the distances the law uses, and the stand-off (m, 0: none).
        """
        if self._resume is not None and self._after_long_spell():
            depth = p.ring_radius - d_rc if type(self._law).wall_on_ring else r_f - d_fc
            if math.isfinite(depth):
                self._anchor = max(self._anchor, depth, 0.0)
        elif self._anchor > 0.0:
            self._anchor = max(0.0, self._anchor - REANCHOR_SPEED * p.dt)
        a = self._anchor
        return (d_fc + a, d_rc + a, a) if a > 0.0 else (d_fc, d_rc, 0.0)

    def _update_radius(self, inp: ControlInputs) -> RadiusState:
        """The radius estimate of this tick (frozen while the law rendered a force)."""
        p = self.params
        rel = inp.finger_rel
        gap = p.ring_radius - math.hypot(rel[0], rel[1]) - inp.finger_radius \
            if _finite(*rel, inp.finger_radius) else math.nan
        self._radius_state = self._radius.update(p.finger_radius, inp.finger_radius,
                                                 inp.finger_sensors, inp.finger_residual, gap,
                                                 self._pressed)
        return self._radius_state

    def _filter_dx(self, dx: tuple[float, float]) -> tuple[float, float]:
        p = self.params
        if self._dx_prev is None:
            self._dx_prev, self._dx_dot = dx, (0.0, 0.0)
            return self._dx_dot
        a = p.dt / (p.dt + 1.0 / (2.0 * math.pi * p.dx_filter_hz))
        raw = ((dx[0] - self._dx_prev[0]) / p.dt, (dx[1] - self._dx_prev[1]) / p.dt)
        self._dx_dot = (self._dx_dot[0] + a * (raw[0] - self._dx_dot[0]),
                        self._dx_dot[1] + a * (raw[1] - self._dx_dot[1]))
        self._dx_prev = dx
        return self._dx_dot

    def _ring_velocity(self, q: tuple[float, float], dq: tuple[float, float],
                       jac: tuple[float, float, float, float]) -> tuple[float, float]:
        """
        The ring's velocity estimate V_r = J q-dot-hat from the encoder angles.

        Each angle goes through a deadband (backlash) of +-``velocity_deadband``: a flip of
        one count back and forth moves nothing once the deadband exceeds half a count, while a
        sustained motion passes with half a count of delay; its difference goes through a
        first-order low-pass at ``ring_vel_filter_hz`` (matched pole). Seeded with the drive's
        velocity on the first tick and after a reset (no spike from a mode change).

        :param q: encoder angles of this tick, rad.
        :param dq: the drive's joint velocities, rad/s (the seed).
        :param jac: J(q), row-major.
        :return: V_r, m/s.
        """
        p = self.params
        w = p.velocity_deadband
        if self._q_band is None:
            self._q_band, self._dq_est = q, dq
        else:
            a = -math.expm1(-2.0 * math.pi * p.ring_vel_filter_hz * p.dt)
            band = (min(max(self._q_band[0], q[0] - w), q[0] + w),
                    min(max(self._q_band[1], q[1] - w), q[1] + w))
            raw = ((band[0] - self._q_band[0]) / p.dt, (band[1] - self._q_band[1]) / p.dt)
            d = self._dq_est
            self._dq_est = (d[0] + a * (raw[0] - d[0]), d[1] + a * (raw[1] - d[1]))
            self._q_band = band
        d = self._dq_est
        return (jac[0] * d[0] + jac[1] * d[1], jac[2] * d[0] + jac[3] * d[1])
