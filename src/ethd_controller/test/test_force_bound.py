"""The force bound: the Cartesian force limit, and gains that ramp in at run time."""

import math

import pytest

from ethd_controller import laws
from ethd_controller.controller import STATUS_OK, ControlInputs, Controller, ControllerParams
from ethd_controller.force_bound import FORCE_LIMIT, GainRamp, limit_force
from ethd_device.device import WORKSPACE_CENTRE, DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.five_bar import fk_jacobian, ik

GEOM = DeviceParams().geometry
WALL_X = 0.015


def pressing(depth):
    """The switch law's finger ``depth`` m past the wall (its avatar), against the ring."""
    finger_x = WALL_X - 0.0075 + depth
    ring_x = finger_x - 0.0045
    q = ik(GEOM, ring_x, WORKSPACE_CENTRE[1])
    return ControlInputs(q=q, dq=(0.0, 0.0), finger=(finger_x, WORKSPACE_CENTRE[1]),
                         finger_vel=(0.0, 0.0), d_finger_center=WALL_X - finger_x,
                         n_finger=(1.0, 0.0), d_ring_center=WALL_X - ring_x, n_ring=(1.0, 0.0))


def ring_force(out, q):
    _, jac = fk_jacobian(GEOM, *q)
    return math.hypot(*laws.transpose_solve(jac, out.torque))


def test_limit_force_scales_down_keeping_the_direction():
    _, jac = fk_jacobian(GEOM, *ik(GEOM, *WORKSPACE_CENTRE))
    tau = laws.transpose_mul(jac, (30.0, -40.0))  # a 50 N force
    got, scaled = limit_force(jac, tau, 5.0)
    f = laws.transpose_solve(jac, got)
    assert scaled and f == pytest.approx((3.0, -4.0))
    assert limit_force(jac, got, 5.0 + 1e-9) == (got, False)


def test_a_deep_push_renders_at_most_the_force_limit():
    c = Controller(ControllerParams(mode='switch'))
    inp = pressing(0.003)  # 3 mm: 3 N asked, under the limit, rendered as asked
    out = c.step(inp)
    assert out.status == STATUS_OK and not out.saturated
    assert ring_force(out, inp.q) == pytest.approx(3.0, rel=1e-6)
    deep = pressing(0.03)  # 30 mm: 30 N asked
    out = c.step(deep)
    assert out.status == STATUS_OK and out.saturated
    assert ring_force(out, deep.q) == pytest.approx(FORCE_LIMIT, rel=1e-9)
    assert out.env_force[0] == pytest.approx(-30.0, rel=1e-6)  # what the scene asked, reported


def test_force_limit_is_a_checked_parameter():
    with pytest.raises(ConfigError, match='force_limit'):
        ControllerParams(force_limit=0.0).validated()
    c = Controller(ControllerParams(mode='switch', force_limit=2.0))
    out = c.step(pressing(0.003))
    assert ring_force(out, pressing(0.003).q) == pytest.approx(2.0, rel=1e-9)


@pytest.mark.parametrize('ramp,ticks_to_full', [(0.5, 500), (0.0, 1)])
def test_a_stiffer_wall_set_while_pressing_ramps_in(ramp, ticks_to_full):
    c = Controller(ControllerParams(mode='switch', gain_ramp=ramp, force_limit=100.0))
    inp = pressing(0.002)
    before = c.step(inp).torque
    c.set_params(k_e=(4000.0, 4000.0))  # 4x: 2 N -> 8 N (a stiffer wall's delay bound: 2.8 ms)
    torques = [c.step(inp).torque for _ in range(ticks_to_full + 5)]
    steps = [abs(b[0] - a[0]) for a, b in zip([before, *torques], torques)]
    full = abs(torques[-1][0] - before[0])
    assert full > 0.5  # the new wall is in
    if ramp:  # no tick carries more than two ramp steps of the change
        assert max(steps) <= 2.0 * full / ticks_to_full
        assert abs(torques[ticks_to_full // 2][0] - before[0]) == pytest.approx(full / 2,
                                                                                  rel=0.02)
    else:
        assert steps[0] == pytest.approx(full)


def test_a_change_during_a_ramp_starts_from_the_gains_in_use():
    r = GainRamp()
    old, new = ControllerParams(), ControllerParams(k_e=(2000.0, 2000.0))
    r.start(old, new, 0.01, 0.001)
    for _ in range(5):
        r.tick()
    mid = r.apply(new)
    assert mid.k_e == pytest.approx((1500.0, 1500.0))
    back = ControllerParams(k_e=(1000.0, 1000.0))
    r.start(mid, back, 0.01, 0.001)
    assert r.apply(back).k_e == pytest.approx((1500.0, 1500.0))  # no jump back
    for _ in range(10):
        r.tick()
    assert not r.running and r.apply(back).k_e == (1000.0, 1000.0)
