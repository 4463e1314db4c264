"""The ring pose a scan is fused with: the joint state carried to the scan's sampling."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from ethd_device.device import DeviceParams
from ethd_device.five_bar import fk, ik, jacobian
from ethd_device.joints import JOINT_NAMES
from ethd_estimator.estimator_node import RING_AHEAD_MAX, ring_at

GEOM = DeviceParams().geometry


def _joint_state(q, dq, names=JOINT_NAMES):
    return SimpleNamespace(name=list(names), position=np.array(q), velocity=np.array(dq))


def test_a_late_joint_state_is_carried_to_the_scan():
    # the ring at 0.45 m/s along x; the newest joint state is 10 ms older than the scan
    q0 = ik(GEOM, 0.0, 0.42)
    dq = np.linalg.solve(np.array(jacobian(GEOM, *q0)).reshape(2, 2), [0.45, 0.0])
    x, y = ring_at(GEOM, _joint_state(q0, dq), 0.010)
    assert math.hypot(x - 0.0045, y - 0.42) < 1e-4  # 4.5 mm of travel, not lost
    # the arrays are read by name: reversed names and arrays are the same reading
    rev = _joint_state(q0[::-1], dq[::-1], JOINT_NAMES[::-1])
    assert ring_at(GEOM, rev, 0.010) == pytest.approx((x, y), abs=1e-15)
    # on time: the reading's own pose, exactly (lockstep's pairing)
    assert ring_at(GEOM, _joint_state(q0, dq), 0.0) == fk(GEOM, *q0)


def test_too_old_or_bad_readings():
    q0 = ik(GEOM, 0.0, 0.42)
    dq = (1.0, -1.0)
    # older than RING_AHEAD_MAX: used as it is (the controller's guard sees its age)
    assert ring_at(GEOM, _joint_state(q0, dq), 2 * RING_AHEAD_MAX) == fk(GEOM, *q0)
    # velocities missing or not finite: as it is
    assert ring_at(GEOM, _joint_state(q0, ()), 0.01) == fk(GEOM, *q0)
    assert ring_at(GEOM, _joint_state(q0, (math.inf, 0.0)), 0.01) == fk(GEOM, *q0)
    # angles not finite or names unknown: no pose
    assert ring_at(GEOM, _joint_state((math.nan, q0[1]), dq), 0.0) is None
    assert ring_at(GEOM, _joint_state(q0, dq, ('a', 'b')), 0.0) is None
