"""The timing guard: delay margins by hand, fallback past the bound, recovery without a jump."""

from __future__ import annotations

import math

import pytest

from ethd_controller.controller import (
    STATUS_OK,
    STATUS_TIMING,
    ControlInputs,
    Controller,
    ControllerParams,
)
from ethd_controller.timing_guard import (
    HYSTERESIS,
    UNSEEN_DELAY_WEIGHT,
    Inertias,
    TimingGuard,
    delay_margin,
    loop_delay_bound,
    unseen_delay_weight,
)
from ethd_device.device import OPERATOR_DAMPING, OPERATOR_MASS, WORKSPACE_CENTRE, DeviceParams
from ethd_device.five_bar import fk, ik

T = 0.001
#: s, the default bound: the 9.0 ms of joint 1's tracking loop
BOUND = 0.00901


def test_delay_margin_by_hand():
    # I = K = B = 1: w_c^2 = (1 + sqrt 5) / 2, PM = atan(w_c), margin PM / w_c
    wc = math.sqrt((1.0 + math.sqrt(5.0)) / 2.0)
    assert delay_margin(1.0, 1.0, 1.0) == pytest.approx(math.atan(wc) / wc, rel=1e-12)
    assert delay_margin(1.0, 1.0, 1.0) == pytest.approx(0.7112, abs=1e-4)
    # pure damping: crossover B / I, 90 degrees of margin
    assert delay_margin(0.0, 2.0, 0.5) == pytest.approx(math.pi / 2 * 0.5 / 2.0)
    # no damping: no margin at all; no gain: no limit
    assert delay_margin(5.0, 0.0, 1.0) == 0.0
    assert delay_margin(0.0, 0.0, 1.0) == math.inf


def test_paper_gains_bound_is_the_tracking_loop_of_joint_1():
    inert = Inertias.at_workspace_centre()
    assert 0.004 < inert.joint[0] < 0.005 and 0.06 < inert.cartesian < 0.09
    p = ControllerParams()
    bound = loop_delay_bound(p.k_t, p.b_t, p.k_e, p.b_e, inert)
    assert bound == pytest.approx(delay_margin(20.0, 0.65, inert.joint[0]))
    assert 0.008 < bound < 0.010  # 9.0 ms
    # the wall loop carries the operator's hand: 14.2 ms (6.3 ms on the ring alone)
    wall = delay_margin(1000.0, 10.0 + OPERATOR_DAMPING, inert.cartesian + OPERATOR_MASS)
    assert 0.013 < wall < 0.015 and delay_margin(1000.0, 10.0, inert.cartesian) < 0.007
    # a much stiffer wall is the smallest margin and tolerates less delay
    stiffer = loop_delay_bound(p.k_t, p.b_t, (20000.0, 20000.0), p.b_e, inert)
    assert stiffer < bound


def _run(guard, seconds, period, latency):
    out = []
    for _ in range(round(seconds / period)):
        out.append(guard.update(period, latency))
    return out


def test_nominal_timing_never_trips_and_a_short_hole_is_tolerated():
    g = TimingGuard(BOUND, T)
    assert all(v.scale == 1.0 for v in _run(g, 5.0, T, 0.001))
    assert g.update(0.010, 0.001).scale == 1.0  # one 10 ms hole
    assert all(v.scale == 1.0 for v in _run(g, 0.5, T, 0.001))


def test_the_issues_real_time_run_trips_within_the_window():
    # 360 Hz with 11.6 ms latency: the run in which the ring swung over 90 mm
    g = TimingGuard(BOUND, T)
    v = _run(g, 1.0, 1 / 360, 0.0116)
    first = next(i for i, x in enumerate(v) if x.scale == 0.0)
    assert first * (1 / 360) < 0.5
    assert 'loop timing' in v[-1].reason and 'over the bound 9.01 ms' in v[-1].reason
    assert v[-1].delay > 0.012  # converging to 11.6 + 2.78 / 2 + 1 = 14.0 ms
    g = TimingGuard(BOUND, T)
    _run(g, 10.0, 1 / 360, 0.0116)
    assert g.delay == pytest.approx(0.0116 + 0.5 / 360 + T, rel=1e-6)


def test_a_long_hole_trips_a_short_one_does_not():
    g = TimingGuard(BOUND, T)
    _run(g, 1.0, T, 0.0005)
    assert g.update(0.040, 0.0005).scale == 1.0  # 40 ms: the average moves by 4.5 ms
    _run(g, 1.0, T, 0.0005)
    assert g.update(0.200, 0.0005).scale == 0.0  # 200 ms without a tick


def test_steady_timing_gives_latency_plus_one_and_a_half_periods():
    g = TimingGuard(BOUND, T)
    assert g.delay == pytest.approx(1.5 * T)  # the seed (lockstep, headless: it stays so)
    _run(g, 10.0, T, 0.003)
    assert g.delay == pytest.approx(0.003 + 1.5 * T, rel=1e-6)


def test_a_hole_counts_for_the_time_the_command_really_aged():
    """One 50 ms hole every 2 s (the process held up; the next joint state 50 ms old)."""
    g = TimingGuard(BOUND, T)
    _run(g, 2.0, T, 0.003)
    before = g.delay
    g.update(0.050, 0.053)           # the tick that ends the hole, its input waited too
    a = -math.expm1(-0.050 / 0.5)
    # the command in force during the hole was 3 ms old when computed: 3 + 25 ms on average
    assert g.delay - before == pytest.approx(a * (0.003 + 0.025 - (before - T)), rel=1e-9)
    full = []
    for _ in range(15):              # 30 s: none of them holds the torque
        full += [v.scale for v in _run(g, 2.0, T, 0.003)]
        g.update(0.050, 0.053)
    assert min(full) == 1.0


def test_recovery_waits_then_ramps_without_a_jump():
    g = TimingGuard(BOUND, T, window=0.1, recover=0.25, ramp=0.1)
    _run(g, 0.5, 1 / 360, 0.0116)
    v = _run(g, 1.5, T, 0.0005)
    scales = [x.scale for x in v]
    back = next(i for i, s in enumerate(scales) if s > 0.0)
    below = next(i for i, x in enumerate(v) if x.delay < HYSTERESIS * BOUND)
    assert (back - below) * T == pytest.approx(0.25, abs=2 * T)
    ramp = scales[back:back + 100]
    assert all(b >= a for a, b in zip(ramp, ramp[1:]))
    assert max(b - a for a, b in zip(ramp, ramp[1:])) <= T / 0.1 + 1e-9
    assert scales[back + 100] == 1.0 and scales[-1] == 1.0
    assert 'ramping in' in v[back].reason and v[back + 100].reason == ''


def _fresh(period, latency):
    q = ik(DeviceParams().geometry, WORKSPACE_CENTRE[0] + 0.001, WORKSPACE_CENTRE[1])
    x, y = fk(DeviceParams().geometry, *q)
    return ControlInputs(q, (0.0, 0.0), (x + 0.002, y), (0.0, 0.0), 0.05, (1.0, 0.0), 0.05,
                         (1.0, 0.0), joint_age=latency, finger_age=latency,
                         contact_age=latency, measurement_age=0.001, period=period)


def test_a_late_loop_is_scheduled_softer_and_comes_back():
    """Within gain_schedule_max of the bound: K / r^2 and B / r, status OK, the reason says."""
    ctl = Controller(ControllerParams(mode='switch'))
    ok = ctl.step(_fresh(T, 0.0005))
    outs = [ctl.step(_fresh(1 / 360, 0.012)) for _ in range(400)]
    last = outs[-1]
    r = last.loop_delay / last.delay_bound
    assert 1.5 < r < 6.0 and last.status == STATUS_OK
    assert 'gains scheduled' in last.reason
    # at rest the torque is the stiffness's: scaled by 1 / r^2 (the schedule's own measure may
    # be a little above the average: within 20 %)
    assert abs(last.torque[0]) == pytest.approx(abs(ok.torque[0]) / r ** 2, rel=0.2)
    outs = [ctl.step(_fresh(T, 0.0005)) for _ in range(3000)]
    assert all(o.status == STATUS_OK for o in outs)
    steps = [abs(b.torque[0] - a.torque[0]) for a, b in zip(outs, outs[1:])]
    assert max(steps) < 0.05 * abs(ok.torque[0])  # the gains come back without a jump
    assert outs[-1].torque == pytest.approx(ok.torque, rel=1e-9) and outs[-1].reason == ''


def test_a_gain_change_while_scheduled_ramps_from_the_gains_set_not_the_scheduled_ones():
    ctl = Controller(ControllerParams(mode='switch'))
    for _ in range(400):
        late = ctl.step(_fresh(1 / 360, 0.012))
    assert 'gains scheduled' in late.reason
    ctl.set_params(b_t=(0.66, 0.3))  # K_t as it was: nothing of it may ramp
    after = ctl.step(_fresh(1 / 360, 0.012))
    assert after.torque[0] == pytest.approx(late.torque[0], rel=0.05)


def test_controller_falls_back_and_comes_back_smoothly():
    # past the schedule (here: no schedule) the torque is zero until the loop is on time again
    ctl = Controller(ControllerParams(mode='switch', gain_schedule_max=1.0))
    ok = ctl.step(_fresh(T, 0.0005))
    assert ok.status == STATUS_OK and ok.torque != (0.0, 0.0)
    assert ok.delay_bound == pytest.approx(ctl.delay_bound)
    # inputs fresh by the stale checks (12 ms < 20 ms) but the loop too slow to be stable
    outs = [ctl.step(_fresh(1 / 360, 0.012)) for _ in range(400)]
    assert outs[-1].status == STATUS_TIMING and outs[-1].torque == (0.0, 0.0)
    assert 'loop timing' in outs[-1].reason and outs[-1].loop_delay > outs[-1].delay_bound
    outs = [ctl.step(_fresh(T, 0.0005)) for _ in range(3000)]
    first = next(o for o in outs if o.status == STATUS_OK)
    assert abs(first.torque[0]) < 0.05 * abs(ok.torque[0])
    assert outs[-1].torque == pytest.approx(ok.torque, rel=1e-9)


def test_lockstep_inputs_never_trip():
    ctl = Controller()
    outs = [ctl.step(_fresh(math.nan, 0.0)) for _ in range(2000)]
    assert all(o.status == STATUS_OK for o in outs)
    assert outs[-1].loop_delay == pytest.approx(1.5 * T)


def test_gain_change_moves_the_bound():
    ctl = Controller()
    before = ctl.delay_bound
    ctl.set_params(k_e=(4000.0, 4000.0))
    assert ctl.delay_bound < before


@pytest.mark.parametrize('bad', [{'timing_margin': 0.0}, {'timing_margin': 5.0},
                                 {'timing_window': math.nan}, {'torque_ramp': -1.0},
                                 {'timing_recover': math.inf}])
def test_bad_guard_parameters_refused(bad):
    from ethd_device.errors import ConfigError
    with pytest.raises(ConfigError, match=next(iter(bad))):
        ControllerParams(**bad).validated()


def test_control_resuming_after_stale_inputs_ramps_in():
    """The ring drifted while the inputs were stale: its force must not come back at once."""
    ctl = Controller(ControllerParams(mode='switch'))
    full = ctl.step(_fresh(T, 0.0005))
    assert full.status == STATUS_OK and full.reason == ''
    old = _fresh(T, 0.0005)._replace(finger_age=0.5)  # the finger estimate 500 ms old
    blip = ctl.step(old)  # one stale tick: the device cannot have moved
    assert blip.status != STATUS_OK and blip.torque == (0.0, 0.0)
    assert ctl.step(_fresh(T, 0.0005)).torque == pytest.approx(full.torque)
    stale = [ctl.step(old) for _ in range(20)]  # 20 ms of stale inputs
    assert all(o.status != STATUS_OK and o.torque == (0.0, 0.0) for o in stale)
    outs = [ctl.step(_fresh(T, 0.0005)) for _ in range(150)]
    assert outs[0].status == STATUS_OK and abs(outs[0].torque[0]) < 0.02 * abs(full.torque[0])
    assert 'ramping in after zero torque (stale input)' in outs[0].reason
    mags = [abs(o.torque[0]) for o in outs]
    assert all(b >= a - 1e-12 for a, b in zip(mags[:100], mags[1:101]))
    assert mags[50] < 0.6 * mags[120] and outs[-1].torque == pytest.approx(full.torque)


def test_hold_then_resume_ramps_in_too():
    ctl = Controller(ControllerParams(mode='switch'))
    ctl.step(_fresh(T, 0.0005))
    full = ctl.step(_fresh(T, 0.0005)).torque
    for _ in range(20):
        assert ctl.hold(2, 'two publishers').torque == (0.0, 0.0)
    assert abs(ctl.step(_fresh(T, 0.0005)).torque[0]) < 0.02 * abs(full[0])


def test_a_resume_ramp_is_not_skipped_when_the_gains_stop_being_scheduled():
    g = TimingGuard(0.009, T, ramp=0.1)
    v = g.restart_ramp(g.update(T, 0.0), 'zero torque (stale input)')
    assert v.scale == pytest.approx(0.01)
    g.skip_ramp()  # the schedule ended: a recovery's ramp would be skipped, a resume's is not
    scales = [g.update(T, 0.0).scale for _ in range(5)]
    assert scales == pytest.approx([0.02, 0.03, 0.04, 0.05, 0.06])
    # scheduled through a trip, the resume's ramp goes on from where it stood
    assert g.scheduled_scale(T) == pytest.approx(0.07)


def test_the_delay_only_the_drive_reports_counts_weighted():
    # the inputs are fresh (latency 0) but the drive applied a command 10 ms old: the part the
    # model does not see (10 ms - one period) counts once at weight 1, 2.2 times for the
    # switch law's wall on the finger's avatar
    seen, echo = 0.5 * T, 0.010 - 0.5 * T  # the command's age: model, and by the report
    for weight in (1.0, UNSEEN_DELAY_WEIGHT):
        g = TimingGuard(1.0, T, window=0.05)
        g.unseen_weight = weight
        for _ in range(2000):
            v = g.update(T, 0.0, applied_age=0.010)
        assert v.delay == pytest.approx(seen + weight * (echo - seen) + T, rel=1e-6)
    assert UNSEEN_DELAY_WEIGHT == 2.2
    assert unseen_delay_weight(wall_on_ring=True) == 1.0
    assert unseen_delay_weight(wall_on_ring=False) == UNSEEN_DELAY_WEIGHT
    # no delay anywhere: the report says one period, the model as much; nothing is added
    g = TimingGuard(1.0, T)
    g.unseen_weight = UNSEEN_DELAY_WEIGHT
    assert g.update(T, 0.0, applied_age=T).delay == pytest.approx(1.5 * T)


def test_each_law_gets_its_weight_and_a_mode_change_switches_it():
    c = Controller(ControllerParams(mode='switch'))
    assert c._guard.unseen_weight == UNSEEN_DELAY_WEIGHT
    c.set_params(mode='smooth')
    assert c._guard.unseen_weight == 1.0
    c.set_params(mode='switch')
    assert c._guard.unseen_weight == UNSEEN_DELAY_WEIGHT
