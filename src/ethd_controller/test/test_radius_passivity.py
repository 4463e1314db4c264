"""Radius estimate and passivity observer: hand-computed cases, gates, fallbacks, params."""

import math

import pytest

from ethd_controller.controller import ControllerParams
from ethd_controller.passivity import (
    VERDICT_ACTIVE,
    VERDICT_IDLE,
    VERDICT_INVALID,
    VERDICT_PASSIVE,
    PassivityObserver,
)
from ethd_controller.radius_estimate import RadiusEstimator, RadiusGate
from ethd_device.errors import ConfigError

DT = 1e-3
GATE = RadiusGate(min_sensors=8, max_residual=3e-4, filter_tau=0.05, confidence_tau=0.05,
                  confident=0.9, handover=0.1, contact_gap=1e-3, near_gap=3e-3)
FAR = 0.004  # m, gap: the finger well inside the ring


def test_first_sample_seeds_then_first_order_filter_and_confidence():
    est = RadiusEstimator(GATE, DT)
    s = est.update(0.011, 0.0075, 16, 1e-4, FAR, False)
    assert s.estimate == 0.0075
    a = 1 - math.exp(-DT / 0.05)
    assert s.confidence == pytest.approx(a)
    assert s.used == 0.011 and s.weight == 0.0   # not confident yet: the fixed R_f
    s = est.update(0.011, 0.0085, 16, 1e-4, FAR, False)
    assert s.estimate == pytest.approx(0.0075 + a * 0.001)
    assert s.confidence == pytest.approx(1 - (1 - a) ** 2)


def test_handover_is_a_ramp_once_confident():
    est = RadiusEstimator(GATE, DT)
    a = 1 - math.exp(-DT / 0.05)
    n_conf = math.ceil(math.log(0.1) / math.log(1 - a))   # ticks to c >= 0.9
    states = [est.update(0.011, 0.0075, 16, 1e-4, FAR, False) for _ in range(n_conf + 100)]
    assert states[n_conf - 2].weight == 0.0 and states[n_conf - 1].weight == pytest.approx(0.01)
    assert states[-1].weight == pytest.approx(1.0)
    assert states[-1].used == pytest.approx(0.0075) and states[-1].reason == ''
    steps = [abs(b.used - a_.used) for a_, b in zip(states, states[1:])]
    assert max(steps) <= 0.0035 * DT / 0.1 + 1e-12       # continuous: no jump in R_f


@pytest.mark.parametrize('radius, sensors, residual, why', [
    (math.nan, 16, 1e-4, 'NaN'), (0.0075, 5, 1e-4, 'sensors'), (0.0075, 16, 1e-3, 'residual'),
    (0.0075, 16, math.nan, 'residual NaN'), (0.05, 16, 1e-4, 'outside')])
def test_bad_samples_are_rejected_with_a_reason_and_fall_back(radius, sensors, residual, why):
    est = RadiusEstimator(GATE, DT)
    for _ in range(500):
        s = est.update(0.011, 0.0075, 16, 1e-4, FAR, False)
    assert s.used == pytest.approx(0.0075)
    for _ in range(1000):
        s = est.update(0.011, radius, sensors, residual, FAR, False)
    assert why in s.reason
    assert s.estimate == pytest.approx(0.0075, abs=1e-5)   # a bad sample never enters it
    assert s.used == 0.011 and s.weight == 0.0            # back to the fixed R_f, by a ramp


def test_frozen_while_pressed_or_against_the_ring_and_near_rejections_ignored():
    est = RadiusEstimator(GATE, DT)
    for _ in range(500):
        s0 = est.update(0.011, 0.0075, 16, 1e-4, FAR, False)
    for gap, pressed in ((FAR, True), (0.0005, False)):
        s = est.update(0.011, 0.0070, 16, 1e-4, gap, pressed)
        assert s.frozen and (s.estimate, s.confidence, s.used) == \
            (s0.estimate, s0.confidence, s0.used)
    s = est.update(0.011, 0.0075, 16, 2e-3, 0.002, False)   # near: bad fit ignored
    assert s.confidence == s0.confidence and 'near the ring' in s.reason


def test_observer_energy_of_a_spring_wall_by_hand():
    obs = PassivityObserver(DT)
    # pushing in at 0.1 m/s against F = -1 N: the operator puts in 0.1 W, 1e-4 J per tick
    s = obs.step((-1.0, 0.0), (0.1, 0.0), True)
    assert (s.power, s.energy, s.verdict) == (pytest.approx(0.1), pytest.approx(1e-4),
                                              VERDICT_PASSIVE)
    s = obs.step((-1.0, 0.0), (-0.3, 0.0), True)           # returns 0.3 W: E = -2e-4 J
    assert s.energy == pytest.approx(-2e-4) and s.verdict == VERDICT_ACTIVE
    assert s.damping == 0.0                                 # controller off
    assert obs.step((0.0, 0.0), (0.1, 0.0), False).verdict == VERDICT_IDLE
    assert obs.energy == 0.0                                # the episode ended


def test_passivity_controller_dissipates_the_excess_within_its_limit():
    obs = PassivityObserver(DT, control=True, damping_max=20.0)
    obs.step((-1.0, 0.0), (0.1, 0.0), True)                 # E = 1e-4
    s = obs.step((-1.0, 0.0), (-0.3, 0.0), True)            # E would be -2e-4
    # alpha = 2e-4 / (1e-3 * 0.09) = 2.22 N.s/m, below the limit: E back to 0
    assert s.damping == pytest.approx(2e-4 / (DT * 0.09))
    assert s.force == pytest.approx((s.damping * 0.3, 0.0))
    assert s.energy == pytest.approx(0.0, abs=1e-15) and s.verdict == VERDICT_PASSIVE
    obs2 = PassivityObserver(DT, control=True, damping_max=1.0)
    s = obs2.step((-10.0, 0.0), (-0.3, 0.0), True)          # E = -3e-3, alpha capped at 1
    assert s.damping == 1.0 and s.energy == pytest.approx(-3e-3 + 0.09e-3)


@pytest.mark.parametrize('force, vel', [((math.nan, 0.0), (0.1, 0.0)),
                                        ((1e308, 0.0), (1e308, 0.0)),
                                        ((1e9, 0.0), (-1e9, 0.0))])
def test_observer_overflow_or_nan_resets_with_no_damping(force, vel):
    obs = PassivityObserver(DT, control=True, damping_max=20.0)
    s = obs.step(force, vel, True)
    assert s.verdict == VERDICT_INVALID and s.damping == 0.0 and s.force == (0.0, 0.0)
    assert s.reason and obs.energy == 0.0


@pytest.mark.parametrize('change', [
    {'finger_radius_source': 'guess'}, {'passivity_control': 'maybe'},
    {'radius_min_sensors': 2}, {'radius_min_sensors': 8.5}, {'radius_max_residual': 0.0},
    {'radius_filter_tau': math.nan}, {'radius_confidence': 0.0},
    {'passivity_damping_max': -1.0}, {'passivity_damping_max': math.inf}])
def test_parameters_validated(change):
    with pytest.raises(ConfigError, match=next(iter(change))):
        ControllerParams(**change).validated()


def test_estimated_source_in_a_headless_run_converges_and_holds_in_contact():
    import numpy as np

    from ethd_analysis.radius_study import convergence_time
    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    cols = run(load_scenario('fig10_switch_over', [
        'controller.finger_radius_source=estimated', 'duration=2.2'])).ticks
    assert convergence_time(cols) < 0.4
    rf = cols['rf_used'][np.hypot(cols['fe_x'], cols['fe_y']) > 0]
    assert len(rf) and np.ptp(rf) == 0.0                     # no change while pressed
    assert cols['rf_used'][0] == 0.011                        # the fixed R_f until confident
    assert set(np.unique(cols['passivity'])) <= {0, 1, 2}


def test_fixed_source_does_not_run_the_estimate_and_a_switch_starts_it_afresh():
    import numpy as np

    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    cols = run(load_scenario('fig10_switch_over', ['duration=0.3'])).ticks
    assert np.all(np.isnan(cols['rf_est'])) and np.all(cols['rf_weight'] == 0.0)
    assert np.all(cols['rf_used'] == 0.011)
    from ethd_controller.controller import ControlInputs, Controller
    ctl = Controller(ControllerParams(finger_radius_source='fixed'))
    inp = ControlInputs((1.9, 1.2), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), math.inf, (0.0, 0.0),
                        math.inf, (0.0, 0.0), finger_rel=(0.0, 0.0), finger_radius=0.008,
                        finger_sensors=16, finger_residual=1e-5)
    ring = ctl.step(inp).ring
    inp = inp._replace(finger=ring)
    out = ctl.step(inp)
    assert math.isnan(out.radius_estimate) and 'fixed' in out.radius_status
    ctl.set_params(finger_radius_source='estimated')
    out = ctl.step(inp)
    assert out.radius_estimate == 0.008 and out.radius_confidence > 0.0
