"""The ring's pose from the encoders: refused outside the workspace, and after a jump."""

import math

import pytest

from ethd_controller.controller import (
    JUMP_HOLD,
    STATUS_INVALID,
    STATUS_OK,
    WORKSPACE_MARGIN,
    ControlInputs,
    Controller,
)
from ethd_device.device import MAX_SPEED, WORKSPACE_CENTRE, WORKSPACE_X, DeviceParams
from ethd_device.five_bar import fk, ik

GEOM = DeviceParams().geometry
DT = 1e-3


def at(x, y, stamp, finger_dx=0.004):
    """Inputs with the ring at (x, y), the finger ``finger_dx`` to its right, a wall far off."""
    return ControlInputs(ik(GEOM, x, y), (0.0, 0.0), (x + finger_dx, y), (0.0, 0.0), 0.1,
                         (1.0, 0.0), 0.1, (1.0, 0.0), stamp=stamp)


@pytest.mark.parametrize('x,ok', [
    (WORKSPACE_X[1] + 0.5 * WORKSPACE_MARGIN, True),
    (WORKSPACE_X[1] + 1.5 * WORKSPACE_MARGIN, False),
    (WORKSPACE_X[0] - 1.5 * WORKSPACE_MARGIN, False),
])
def test_ring_outside_the_workspace_is_refused(x, ok):
    out = Controller().step(at(x, WORKSPACE_CENTRE[1], 0.0))
    assert (out.status == STATUS_OK) == ok
    if not ok:
        assert 'outside the workspace' in out.reason and out.torque == (0.0, 0.0)


def test_swapped_joints_put_the_ring_outside_the_workspace():
    q = ik(GEOM, *WORKSPACE_CENTRE)
    assert math.dist(fk(GEOM, q[1], q[0]), WORKSPACE_CENTRE) > 0.1
    inp = at(*WORKSPACE_CENTRE, 0.0)._replace(q=(q[1], q[0]))
    out = Controller().step(inp)
    assert out.status == STATUS_INVALID and out.torque == (0.0, 0.0)


def test_a_jump_is_refused_until_the_pose_is_continuous_again():
    c = Controller()
    x, y = WORKSPACE_CENTRE
    t = 0.0
    for _ in range(20):  # tracking at 0.45 m/s: continuous
        x += 0.45 * DT
        t += DT
        assert c.step(at(x, y, t)).status == STATUS_OK
    full = c.step(at(x, y, t + DT)).torque
    t += DT
    x += 0.03  # 30 mm in one tick: 30 m/s
    t += DT
    out = c.step(at(x, y, t))
    assert out.status == STATUS_INVALID and 'jumped 30 mm' in out.reason
    assert out.torque == (0.0, 0.0)
    held = 0
    while True:
        t += DT
        out = c.step(at(x, y, t))
        if out.status == STATUS_OK:
            break
        assert 'jumped' in out.reason
        held += 1
    assert held == pytest.approx(JUMP_HOLD / DT, abs=1)
    # and the torque ramps back in (the finger 4 mm off: the same tracking torque as before)
    assert 0.0 < abs(out.torque[0]) < 0.5 * abs(full[0])


def test_the_jump_bound_follows_the_time_between_samples():
    c = Controller()
    x, y = WORKSPACE_CENTRE
    assert c.step(at(x, y, 0.0)).status == STATUS_OK
    # 20 ms without joint states: 20 mm is within MAX_SPEED x 20 ms
    step = 0.9 * MAX_SPEED * 0.02
    assert c.step(at(x + step, y, 0.02)).status == STATUS_OK
    out = c.step(at(x + step + 2 * MAX_SPEED * DT, y, 0.021))
    assert out.status == STATUS_INVALID and 'jumped' in out.reason


def test_control_resumed_with_scheduled_gains_still_ramps_in():
    """The gains scheduled on a late loop do not put the whole torque back at once."""
    c = Controller()
    x, y = WORKSPACE_CENTRE
    late = 12  # ticks: the drive applies the command of 12 ms ago
    sent = []
    t = 0.0
    for k in range(400):
        t += DT
        applied = sent[-late] if len(sent) >= late else (math.nan, math.nan)
        # the finger moving about in the ring: every command differs (the report tells which)
        out = c.step(at(x, y, t, 0.004 + 0.001 * math.sin(k / 7))._replace(applied=applied,
                                                                          period=DT))
        sent.append(out.torque)
    assert out.status == STATUS_OK and 'gains scheduled' in out.reason
    steady = abs(out.torque[0])
    for _ in range(50):  # the finger estimate stops coming: zero torque
        t += DT
        out = c.step(at(x, y, t)._replace(finger_age=math.inf, period=DT))
        sent.append(out.torque)
    assert out.torque == (0.0, 0.0)
    outs = []
    for _ in range(5):  # back: the first ticks of the resume ramp (torque_ramp 0.1 s)
        t += DT
        outs.append(c.step(at(x, y, t, 0.004 + 0.001 * math.sin(k / 7))._replace(
            applied=sent[-late], period=DT)))
        sent.append(outs[-1].torque)
    assert all(o.status == STATUS_OK and 'ramping in' in o.reason for o in outs)
    assert any('gains scheduled' in o.reason for o in outs)
    assert max(abs(o.torque[0]) for o in outs) < 0.2 * steady
