"""Kinematics and dynamics of the five-bar against hand-derived facts."""

import math

import numpy as np
import pytest

from ethd_device.device import WORKSPACE_CENTRE, DeviceParams, apparent_mass, mass_matrix
from ethd_device.errors import KinematicsError
from ethd_device.five_bar import (
    FiveBarGeometry,
    cartesian_stiffness,
    fk,
    ik,
    jacobian,
    ring_position_at,
)

GEOM = FiveBarGeometry()


@pytest.mark.parametrize('x,y', [(0.0, 0.42), (0.03, 0.40), (-0.04, 0.45), (0.05, 0.38)])
def test_ik_fk_round_trip(x, y):
    q = ik(GEOM, x, y)
    px, py = fk(GEOM, *q)
    assert px == pytest.approx(x, abs=1e-12)
    assert py == pytest.approx(y, abs=1e-12)


def test_fk_hand_computed_symmetric_pose():
    # q1 = pi - q2 by symmetry: elbows at (-a/2 + l1 cos q1, l1 sin q1), P on the y axis
    q2 = math.radians(60.0)
    q1 = math.pi - q2
    x, y = fk(GEOM, q1, q2)
    bx = 0.075 + 0.25 * math.cos(q2)
    by = 0.25 * math.sin(q2)
    assert x == pytest.approx(0.0, abs=1e-12)
    assert y == pytest.approx(by + math.sqrt(0.30 ** 2 - bx ** 2), abs=1e-12)


@pytest.mark.parametrize('x,y', [(0.0, 0.42), (0.04, 0.41), (-0.03, 0.44)])
def test_jacobian_matches_finite_differences(x, y):
    q1, q2 = ik(GEOM, x, y)
    j = np.array(jacobian(GEOM, q1, q2)).reshape(2, 2)
    h = 1e-7
    num = np.zeros((2, 2))
    for i in range(2):
        dq = [0.0, 0.0]
        dq[i] = h
        p_plus = np.array(fk(GEOM, q1 + dq[0], q2 + dq[1]))
        p_minus = np.array(fk(GEOM, q1 - dq[0], q2 - dq[1]))
        num[:, i] = (p_plus - p_minus) / (2 * h)
    np.testing.assert_allclose(j, num, rtol=1e-6, atol=1e-9)


def test_cartesian_stiffness_at_centre_in_paper_range():
    q = np.array(ik(GEOM, *WORKSPACE_CENTRE))
    k = cartesian_stiffness(GEOM, q, np.diag([20.0, 15.0]))
    assert 240.0 <= k[0, 0] <= 320.0
    assert 240.0 <= k[1, 1] <= 320.0


def test_apparent_mass_allows_paper_tracking():
    # lag m a / K_x at 10 m/s^2 must stay below the 4.5 mm clearance
    dev = DeviceParams()
    q = ik(dev.geometry, *WORKSPACE_CENTRE)
    m = apparent_mass(dev, *q)
    assert max(m[0], m[3]) < 0.13
    assert max(m[0], m[3]) * 10.0 / 240.0 < 0.0045


def test_mass_matrix_symmetric_positive_definite():
    dev = DeviceParams()
    m = np.array(mass_matrix(dev, *ik(dev.geometry, 0.02, 0.43))).reshape(2, 2)
    np.testing.assert_allclose(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0)


def test_unreachable_point_raises():
    with pytest.raises(KinematicsError):
        ik(GEOM, 0.0, 1.0)


def test_encoder_resolution():
    dev = DeviceParams()
    assert dev.encoder_resolution == pytest.approx(2 * math.pi / 40000)


def test_ring_position_of_bad_readings_is_nan():
    import math

    from ethd_device.device import DeviceParams
    from ethd_device.five_bar import fk, ik, ring_position
    g = DeviceParams().geometry
    q = ik(g, 0.0, 0.42)
    assert ring_position(g, q) == fk(g, *q)
    from ethd_device.errors import KinematicsError
    unreachable = None
    for a in range(0, 628, 10):
        try:
            fk(g, a / 100, a / 100 + 3.14)
        except KinematicsError:
            unreachable = (a / 100, a / 100 + 3.14)
            break
    assert unreachable is not None
    for bad in ((), (q[0],), (math.nan, q[1]), (q[0], math.inf), unreachable):
        assert all(math.isnan(v) for v in ring_position(g, bad)), bad


def test_fk_jacobian_is_its_reference_bit_for_bit():
    import random

    from ethd_device.five_bar import fk_jacobian, fk_jacobian_reference
    rnd = random.Random(3)
    geom = GEOM
    checked = 0
    for _ in range(20000):
        q1, q2 = rnd.uniform(-1.0, 4.2), rnd.uniform(-1.0, 4.2)
        try:
            want = fk_jacobian_reference(geom, q1, q2)
        except KinematicsError as exc:
            try:
                fk_jacobian(geom, q1, q2)
            except KinematicsError as mine:
                assert str(mine) == str(exc)
                continue
            raise AssertionError(f'no KinematicsError at {q1}, {q2}') from None
        assert fk_jacobian(geom, q1, q2) == want
        checked += 1
    assert checked > 10000


def test_ring_position_at_carries_a_reading_at_its_joint_velocities():
    # the ring moving along x at 0.45 m/s (the paper's peak speed) through the workspace centre
    x0, y0, v = 0.0, 0.42, 0.45
    q0 = ik(GEOM, x0, y0)
    jac = np.array(jacobian(GEOM, *q0)).reshape(2, 2)
    dq = np.linalg.solve(jac, [v, 0.0])
    for ahead in (0.001, 0.01, -0.01):
        x, y = ring_position_at(GEOM, q0, dq, ahead)
        assert x == pytest.approx(fk(GEOM, q0[0] + dq[0] * ahead, q0[1] + dq[1] * ahead)[0])
        # against the straight line the ring really takes: second order in ahead (10 ms:
        # 4.5 mm of travel, under 0.1 mm off), where the reading's own pose is 4.5 mm off
        assert math.hypot(x - (x0 + v * ahead), y - y0) < 0.1e-3 * (ahead / 0.01) ** 2 + 1e-9
    # no time apart, or no usable velocity: the reading's own pose
    assert ring_position_at(GEOM, q0, dq, 0.0) == fk(GEOM, *q0)
    assert ring_position_at(GEOM, q0, (math.nan, math.nan), 0.01) == fk(GEOM, *q0)
    assert ring_position_at(GEOM, q0, (), 0.01) == fk(GEOM, *q0)
    assert all(math.isnan(c) for c in ring_position_at(GEOM, (math.nan, 0.0), dq, 0.01))
