"""The torque gate: stale commands stop the drives, limits hold, no torque uncalibrated."""

import math

from ethd_drive.device_file import load_device_file
from ethd_drive.torque_gate import TorqueGate


def _gate(calibrated=True):
    dev = load_device_file()
    g = TorqueGate(dev.joints, dev.torque_timeout, calibrated)
    g.start(100.0)
    return g


def test_fresh_limited_stale():
    g = _gate()
    q = (1.0, 2.0)
    assert g.decide(100.005, q).stop is False  # the first command may take 0.5 s
    assert not g.decide(100.4, q).stop and g.decide(100.4, q).torque == (0.0, 0.0)
    assert 'no torque command in 0.5 s' in g.decide(100.51, q).reason
    g.take((1.5, -9.0), 100.03)
    d = g.decide(100.031, q)
    assert d.torque == (1.5, -4.0) and not d.stop and 'joint2 limited to 4 N.m' in d.reason
    d = g.decide(100.03 + 0.021, q)
    assert d.stop and d.torque == (0.0, 0.0) and 'stale torque command' in d.reason
    g.take(None, 100.06)  # an invalid command: zero torque, but not stale
    assert g.decide(100.061, q) == ((0.0, 0.0), False, '')


def test_outside_the_limits_and_uncalibrated():
    g = _gate()
    g.take((1.0, 1.0), 100.0)
    d = g.decide(100.001, (0.1, math.nan))
    assert d.torque == (0.0, 0.0) and not d.stop
    assert 'joint1 at 0.100 rad is outside its limits' in d.reason
    g = _gate(calibrated=False)
    g.take((1.0, 1.0), 100.0)
    assert g.decide(100.001, (1.0, 1.0)).stop
