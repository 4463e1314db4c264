"""The controller object: both laws, saturation, safety, atomic parameter changes."""

import math

import pytest

from ethd_controller.controller import (
    SKEW_TOLERANCE,
    STATUS_INVALID,
    STATUS_OK,
    STATUS_STALE,
    ControlInputs,
    Controller,
    ControllerParams,
)
from ethd_device.device import WORKSPACE_CENTRE, DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.five_bar import ik

GEOM = DeviceParams().geometry
Q = ik(GEOM, *WORKSPACE_CENTRE)
WALL_X = 0.015


def inputs(finger_x=0.0, ring_x=0.0, **kw):
    q = ik(GEOM, ring_x, WORKSPACE_CENTRE[1])
    base = dict(q=q, dq=(0.0, 0.0), finger=(finger_x, WORKSPACE_CENTRE[1]),
                finger_vel=(0.0, 0.0), d_finger_center=WALL_X - finger_x, n_finger=(1.0, 0.0),
                d_ring_center=WALL_X - ring_x, n_ring=(1.0, 0.0))
    base.update(kw)
    return ControlInputs(**base)


def test_centred_far_from_wall_gives_zero_torque():
    out = Controller().step(inputs(-0.03, -0.03))
    assert out.status == STATUS_OK
    assert out.torque == pytest.approx((0.0, 0.0), abs=1e-9)


def test_tracking_pulls_ring_towards_finger():
    out = Controller().step(inputs(-0.028, -0.03))
    assert out.tracking_force[0] > 0.3  # ~K_x * 2 mm
    assert out.env_force == (0.0, 0.0)


def test_switch_law_renders_wall_and_turns_tracking_off():
    c = Controller(ControllerParams(mode='switch'))
    out = c.step(inputs(0.009, 0.0045))  # avatar periphery 1.5 mm into the wall
    assert out.env_force[0] == pytest.approx(-1.5, rel=1e-6)
    assert out.switch_gain == pytest.approx(math.exp(-150.0))
    assert abs(out.tracking_force[0]) < 1e-6


def test_smooth_law_beta_and_ring_avatar_force():
    c = Controller(ControllerParams(mode='smooth'))
    # finger avatar (R_f,max) 2 mm into the wall, ring avatar periphery 1 mm into it
    out = c.step(inputs(0.006, 0.004))
    assert out.beta == pytest.approx(0.01)
    assert out.env_force[0] == pytest.approx(-1.0, rel=1e-6)


def test_torque_saturates():
    c = Controller(ControllerParams(torque_limit=0.5))
    out = c.step(inputs(0.02, 0.0, d_finger_center=1.0, d_ring_center=1.0))
    assert max(abs(t) for t in out.torque) == pytest.approx(0.5)
    assert out.saturated


@pytest.mark.parametrize('field,value', [
    ('finger', (math.nan, 0.42)), ('finger_vel', (math.inf, 0.0)), ('q', (math.nan, 1.0)),
    ('n_finger', (math.nan, 0.0)),
])
def test_nan_or_inf_input_gives_zero_torque(field, value):
    out = Controller().step(inputs(0.01, 0.0, **{field: value}))
    assert out.status == STATUS_INVALID
    assert out.torque == (0.0, 0.0)


@pytest.mark.parametrize('field', ['joint_age', 'finger_age', 'contact_age'])
def test_stale_input_gives_zero_torque_then_recovers(field):
    c = Controller()
    out = c.step(inputs(0.01, 0.0, **{field: 0.5}))
    assert out.status == STATUS_STALE and out.torque == (0.0, 0.0)
    assert field.split('_')[0] in out.reason
    out = c.step(inputs(0.01, 0.0))
    assert out.status == STATUS_OK and out.torque != (0.0, 0.0)


def test_missing_measurement_gives_zero_torque():
    out = Controller().step(inputs(0.01, 0.0, measurement_age=math.inf))
    assert out.status == STATUS_STALE and out.torque == (0.0, 0.0)


def test_invalid_mode_rejected_old_mode_kept():
    c = Controller(ControllerParams(mode='switch'))
    with pytest.raises(ConfigError, match='control_mode'):
        c.set_params(mode='bogus')
    assert c.mode == 'switch'


def test_invalid_change_is_atomic():
    c = Controller()
    with pytest.raises(ConfigError):
        c.set_params(mode='smooth', alpha=-1.0)
    assert c.mode == 'switch' and c.params.alpha == 100.0


def test_mode_change_between_ticks_has_no_extra_jump():
    # approaching the wall, both laws defined; the jump at the change equals the difference
    # of the two laws at that state (the change itself adds no derivative spike)
    c = Controller(ControllerParams(mode='switch'))
    for k in range(20):
        c.step(inputs(0.004 + 1e-5 * k, 0.0))
    state = inputs(0.0042, 0.0)
    c.set_params(mode='smooth')
    after = c.step(state)
    fresh = Controller(ControllerParams(mode='smooth')).step(state)
    assert after.torque == pytest.approx(fresh.torque, abs=1e-9)


@pytest.mark.parametrize('field', ['joint_age', 'finger_age', 'contact_age'])
def test_stamp_in_the_future_gives_zero_torque(field):
    out = Controller().step(inputs(0.01, 0.0, **{field: -3600.0}))
    assert out.status == STATUS_INVALID and out.torque == (0.0, 0.0)
    assert 'stamp in the future' in out.reason


def test_clock_skew_within_tolerance_accepted():
    out = Controller().step(inputs(0.01, 0.0, joint_age=-0.5 * SKEW_TOLERANCE,
                                   finger_age=-0.5 * SKEW_TOLERANCE))
    assert out.status == STATUS_OK


@pytest.mark.parametrize('age', [-1.0, -1e-6, math.nan])
def test_negative_or_nan_measurement_age_invalid(age):
    out = Controller().step(inputs(0.01, 0.0, measurement_age=age))
    assert out.status == STATUS_INVALID and out.torque == (0.0, 0.0)


@pytest.mark.parametrize('kw,match', [
    (dict(q=(Q[0] + 2 * math.pi * 100, Q[1])), 'joint range'),
    (dict(q=(-Q[0], Q[1])), 'joint range'),
    (dict(dq=(1e4, 0.0)), 'ring speed'),
    (dict(finger_vel=(50.0, 0.0)), 'finger speed'),
    (dict(finger=(1.0, 0.42)), 'from the ring centre'),
    (dict(n_finger=(2.0, 0.0)), 'finger normal'),
    (dict(n_ring=(0.5, 0.5)), 'ring normal'),
    (dict(d_finger_center=-math.inf), 'finger centre distance'),
    (dict(d_ring_center=-math.inf), 'ring centre distance'),
])
def test_implausible_finite_inputs_refused(kw, match):
    c = Controller()
    out = c.step(inputs(0.01, 0.0, **kw))
    assert out.status == STATUS_INVALID and out.torque == (0.0, 0.0)
    assert match in out.reason
    assert c.step(inputs(0.01, 0.0)).status == STATUS_OK


def test_free_space_normals_and_distances_accepted():
    out = Controller().step(inputs(0.0, 0.0, n_finger=(0.0, 0.0), n_ring=(0.0, 0.0),
                                   d_finger_center=math.nan, d_ring_center=math.inf))
    assert out.status == STATUS_OK


def test_ring_velocity_estimate_ignores_a_flipping_count():
    # issue 11: in steady contact one encoder count flips back and forth; the deadband keeps
    # it out of eq (10)'s d_r-dot, so F_e does not ripple through B_e
    res = DeviceParams().encoder_resolution
    q0 = ik(DeviceParams().geometry, *WORKSPACE_CENTRE)
    q0 = (round(q0[0] / res) * res, round(q0[1] / res) * res)
    ctl = Controller(ControllerParams())
    jac = (1.0, 0.0, 0.0, 1.0)
    for k in range(200):
        q = (q0[0], q0[1] + (res if k % 3 == 0 else 0.0))
        v = ctl._ring_velocity(q, (0.0, 0.0), jac)
        if k > 20:  # after the first tick's half-count settling
            assert abs(v[0]) < 1e-6 and abs(v[1]) < 1e-6
    plain = Controller(ControllerParams(velocity_deadband=0.0))
    peak = 0.0
    for k in range(200):
        q = (q0[0], q0[1] + (res if k % 3 == 0 else 0.0))
        peak = max(peak, abs(plain._ring_velocity(q, (0.0, 0.0), jac)[1]))
    assert peak > 0.05  # rad/s: without the deadband the flip is a velocity


def test_ring_velocity_estimate_follows_a_ramp():
    res = DeviceParams().encoder_resolution
    ctl = Controller(ControllerParams())
    jac = (1.0, 0.0, 0.0, 1.0)
    rate = 0.5  # rad/s: 3 counts per tick
    for k in range(100):
        q = round(1.0 + rate * k * 1e-3, 12)
        v = ctl._ring_velocity((round(q / res) * res, 0.5), (rate, 0.0), jac)
    assert v[0] == pytest.approx(rate, rel=0.1) and v[1] == 0.0


@pytest.mark.parametrize('change', [{'velocity_deadband': -1e-4},
                                    {'velocity_deadband': math.nan},
                                    {'ring_vel_filter_hz': 0.0}])
def test_ring_velocity_parameters_validated(change):
    with pytest.raises(ConfigError):
        ControllerParams(**change).validated()


def test_relative_frame_uses_the_sensed_offset():
    """tracking_frame relative: eps_X = X_f/r - dX (hand computed), whatever X_f/0 says."""
    from ethd_controller import laws
    from ethd_device.five_bar import fk_jacobian
    ctl = Controller(ControllerParams(tracking_frame='relative'))
    # the base-frame estimate says "centred", the ring sensors say 2 mm right: the sensors win
    out = ctl.step(inputs(-0.03, -0.03, finger_rel=(0.002, 0.0)))
    assert out.status == STATUS_OK
    q = ik(GEOM, -0.03, WORKSPACE_CENTRE[1])
    _, j = fk_jacobian(GEOM, *q)
    e_theta = laws.solve2(j, (0.002, 0.0))  # far from the wall: dX = 0, at rest: no D term
    p = ControllerParams()
    tau = (p.k_t[0] * e_theta[0], p.k_t[1] * e_theta[1])
    assert out.torque == pytest.approx(tau, rel=1e-9)
    base = Controller().step(inputs(-0.03, -0.03, finger_rel=(0.002, 0.0)))
    assert base.torque == pytest.approx((0.0, 0.0), abs=1e-9)  # base frame ignores X_f/r


def test_relative_frame_needs_a_finite_offset():
    ctl = Controller(ControllerParams(tracking_frame='relative'))
    assert ctl.step(inputs(-0.03, -0.03)).status == STATUS_INVALID  # finger_rel NaN
    with pytest.raises(ConfigError, match='tracking_frame'):
        ControllerParams(tracking_frame='world').validated()


def _pd(eps, eps_dot, ring_x=-0.03):
    """tau_t of eq (2) for a Cartesian error and its derivative at ring_x (hand computed)."""
    from ethd_controller import laws
    from ethd_device.five_bar import fk_jacobian
    _, j = fk_jacobian(GEOM, *ik(GEOM, ring_x, WORKSPACE_CENTRE[1]))
    e, ed = laws.solve2(j, eps), laws.solve2(j, eps_dot)
    p = ControllerParams()
    return (p.k_t[0] * e[0] + p.b_t[0] * ed[0], p.k_t[1] * e[1] + p.b_t[1] * ed[1])


def test_difference_derivative_is_the_filtered_difference_of_the_error():
    """Eq (2)'s s with derivative difference: is the error's low-passed backward difference."""
    p = ControllerParams(tracking_frame='relative', derivative='difference',
                         derivative_filter_hz=50.0)
    ctl = Controller(p)
    # first tick: seeded from the estimate (finger_vel = 0, ring at rest): no D term, no spike
    out = ctl.step(inputs(-0.03, -0.03, finger_rel=(0.001, 0.0), finger_vel=(0.3, 0.0)))
    assert out.torque == pytest.approx(_pd((0.001, 0.0), (0.3, 0.0)), rel=1e-9)
    a = p.dt / (p.dt + 1.0 / (2.0 * math.pi * 50.0))
    rate = 0.3 + a * ((0.0015 - 0.001) / p.dt - 0.3)  # the filter moves from its seed
    out = ctl.step(inputs(-0.03, -0.03, finger_rel=(0.0015, 0.0), finger_vel=(0.9, 0.0)))
    assert out.torque == pytest.approx(_pd((0.0015, 0.0), (rate, 0.0)), rel=1e-9)
    est = Controller(ControllerParams(tracking_frame='relative'))  # the estimate's velocity
    est.step(inputs(-0.03, -0.03, finger_rel=(0.001, 0.0)))
    out = est.step(inputs(-0.03, -0.03, finger_rel=(0.0015, 0.0), finger_vel=(0.2, 0.0)))
    assert out.torque == pytest.approx(_pd((0.0015, 0.0), (0.2, 0.0)), rel=1e-9)


def test_difference_derivative_of_the_wall_distance():
    """Eq (6)'s B_e s d_f from the finger estimate's difference, not the filter's velocity."""
    p = ControllerParams(mode='switch', derivative='difference', derivative_filter_hz=1e4)
    ctl = Controller(p)
    ctl.step(inputs(0.009, 0.0045, finger_vel=(0.0, 0.0)))  # 1.5 mm into the wall
    out = ctl.step(inputs(0.0091, 0.0045, finger_vel=(-0.5, 0.0)))  # 0.1 mm deeper in 1 ms
    a = p.dt / (p.dt + 1.0 / (2.0 * math.pi * 1e4))
    v = a * 0.0001 / p.dt
    assert out.env_force[0] == pytest.approx(-(1000.0 * 0.0016 + 10.0 * v), rel=1e-9)


def test_difference_derivative_reseeds_after_a_refused_tick():
    """A zero-torque tick forgets the last error: the next difference is not across the gap."""
    ctl = Controller(ControllerParams(tracking_frame='relative', derivative='difference'))
    ctl.step(inputs(-0.03, -0.03, finger_rel=(0.0, 0.0)))
    assert ctl.step(inputs(-0.03, -0.03, finger_rel=(0.0, 0.0),
                           finger_age=1.0)).status == STATUS_STALE
    out = ctl.step(inputs(-0.03, -0.03, finger_rel=(0.002, 0.0)))
    assert out.status == STATUS_OK
    assert out.tracking_force[0] == pytest.approx(
        Controller(ControllerParams(tracking_frame='relative')).step(
            inputs(-0.03, -0.03, finger_rel=(0.002, 0.0))).tracking_force[0], rel=1e-9)


@pytest.mark.parametrize('change', [{'derivative': 'velocity'}, {'derivative_filter_hz': 0.0},
                                    {'derivative_filter_hz': math.inf}])
def test_derivative_parameters_validated(change):
    with pytest.raises(ConfigError, match='derivative'):
        ControllerParams(**change).validated()


def test_wall_re_anchored_after_zero_torque_comes_back_at_a_bounded_speed():
    """Pushed 20 mm into the wall while the torque was zero: F_e starts from 0, not 20 N."""
    from ethd_controller.controller import REANCHOR_SPEED
    c = Controller(ControllerParams(mode='smooth'))
    deep = inputs(0.024, 0.023)  # the ring avatar's periphery 20 mm into the wall at 15 mm
    k_e = 1000.0
    assert c.step(deep).env_force[0] == pytest.approx(-20.0, rel=1e-6)  # no spell: all of it
    stale = deep._replace(finger_age=0.5)
    assert all(c.step(stale).torque == (0.0, 0.0) for _ in range(20))  # 20 ms of zero torque
    outs = [c.step(deep) for _ in range(1300)]
    assert outs[0].status == STATUS_OK and abs(outs[0].env_force[0]) < 1e-9
    assert 'surfaces re-anchored 20.0 mm after zero torque' in outs[0].reason
    for n in (200, 500, 900):  # past the 0.1 s torque ramp: F_e = K_e x the depth regained
        assert abs(outs[n].env_force[0]) == pytest.approx(k_e * REANCHOR_SPEED * n * 1e-3,
                                                          abs=0.05)
    assert outs[-1].env_force[0] == pytest.approx(-20.0, rel=1e-6) and outs[-1].reason == ''


def test_no_re_anchoring_outside_the_wall_or_after_a_blip():
    c = Controller(ControllerParams(mode='switch'))
    free = inputs(-0.03, -0.03)
    c.step(free)
    for _ in range(20):
        c.step(free._replace(finger_age=0.5))
    assert 're-anchored' not in c.step(free).reason  # in free space: nothing to re-anchor
    c = Controller(ControllerParams(mode='switch'))
    pressed = inputs(0.009, 0.0045)  # the finger's avatar 1.5 mm into the wall
    full = c.step(pressed).env_force[0]
    assert full == pytest.approx(-1.5, rel=1e-6)
    c.step(pressed._replace(finger_age=0.5))  # one refused tick: the device cannot have moved
    out = c.step(pressed)
    assert out.env_force[0] == pytest.approx(full) and 're-anchored' not in out.reason
