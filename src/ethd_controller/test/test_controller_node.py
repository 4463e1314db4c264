"""The node's adapter: input ages from stamps and arrival times, parameter ranges."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from ethd_controller.controller import STATUS_INVALID, STATUS_OK, STATUS_STALE, Controller
from ethd_controller.controller_node import PARAMS, inputs
from ethd_device.device import RING_RADIUS, WORKSPACE_CENTRE, DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.five_bar import ik
from ethd_ros.ticks import TRIGGER

NOW = 1_000 * 1_000_000_000  # ns
Q = ik(DeviceParams().geometry, *WORKSPACE_CENTRE)


def _hdr(stamp_ns: int) -> SimpleNamespace:
    return SimpleNamespace(stamp=SimpleNamespace(sec=stamp_ns // 1_000_000_000,
                                                 nanosec=stamp_ns % 1_000_000_000))


def _msgs(stamp_ns: int, measurement_age: float = 0.001) -> tuple:
    js = SimpleNamespace(header=_hdr(stamp_ns), name=['joint1', 'joint2'], position=list(Q),
                         velocity=[0.0, 0.0], effort=[])
    v2 = SimpleNamespace
    fs = SimpleNamespace(header=_hdr(stamp_ns), valid=True, measurement_age=measurement_age,
                         position_base=v2(x=0.001, y=WORKSPACE_CENTRE[1]),
                         position_ring=v2(x=0.001, y=0.0),
                         velocity=v2(x=0.0, y=0.0), frame=0, velocity_ring=v2(x=0.0, y=0.0),
                         radius=math.nan, sensors_used=16, fit_residual=math.nan,
                         ring_position=v2(x=0.0, y=WORKSPACE_CENTRE[1]))
    # a wall 20 mm to the right of the workspace centre, facing -x
    wall = SimpleNamespace(id='wall', type='half_plane',
                           values=[0.02, WORKSPACE_CENTRE[1], -1.0, 0.0])
    cs = SimpleNamespace(header=_hdr(stamp_ns), objects=[wall], blend_radius=0.0, reach=0.06,
                         scene_version=0, ramp_scale=1.0, ramp_rate=0.0, finger_radius=0.0075,
                         ring_radius=RING_RADIUS)
    return js, fs, cs


def test_fresh_inputs_ok():
    out = Controller().step(inputs(NOW, *_msgs(NOW - 1_000_000), {TRIGGER: 0.001,
                                                                   'finger': 0.001,
                                                                   'contact': 0.001}))
    assert out.status == STATUS_OK


def test_future_stamps_refused():
    out = Controller().step(inputs(NOW, *_msgs(NOW + 3600 * 1_000_000_000), {
        TRIGGER: 0.0, 'finger': 0.0, 'contact': 0.0}))
    assert out.status == STATUS_INVALID and out.torque == (0.0, 0.0)
    assert 'stamp in the future' in out.reason


def test_input_that_arrived_long_ago_is_stale_whatever_its_stamp():
    # stamped "now" by a sender whose clock runs ahead, but it arrived 1 s ago
    out = Controller().step(inputs(NOW, *_msgs(NOW), {TRIGGER: 1.0, 'finger': 1.0,
                                                      'contact': 1.0}))
    assert out.status == STATUS_STALE and out.torque == (0.0, 0.0)


def test_negative_measurement_age_field_refused():
    js, fs, cs = _msgs(NOW - 1_000_000, measurement_age=-1e-6)
    out = Controller().step(inputs(NOW, js, fs, cs, {TRIGGER: 0.0, 'finger': 0.0,
                                                      'contact': 0.0}))
    assert out.status == STATUS_INVALID


def test_lockstep_ages_unchanged():
    inp = inputs(NOW, *_msgs(NOW))
    assert (inp.joint_age, inp.finger_age, inp.contact_age) == (0.0, 0.0, 0.0)
    assert inp.measurement_age == 0.001


def _spec(name: str):
    return next(s for s in PARAMS if s.name == name)


def test_torque_limit_range_is_the_devices():
    spec = _spec('torque_limit')
    assert spec.hi == DeviceParams().torque_limit
    assert spec.check(DeviceParams().torque_limit) is None
    assert 'above the maximum' in spec.check(DeviceParams().torque_limit + 0.1)


@pytest.mark.parametrize('name', ['finger_radius', 'finger_radius_max'])
def test_finger_radii_fit_in_the_ring(name):
    assert _spec(name).hi <= RING_RADIUS
    assert _spec(name).check(0.05) is not None


def test_ring_radius_range_around_the_rings():
    spec = _spec('ring_radius')
    assert spec.lo <= RING_RADIUS <= spec.hi
    assert spec.check(0.1) is not None and spec.check(0.001) is not None
    assert not math.isinf(spec.hi)


def test_the_local_model_gives_the_distances():
    inp = inputs(NOW, *_msgs(NOW))
    assert inp.d_finger_center == pytest.approx(0.02 - 0.001)   # the finger at x = 1 mm
    assert inp.n_finger == (1.0, 0.0)                           # into the wall


def test_a_malformed_model_is_refused():
    js, fs, cs = _msgs(NOW)
    cs.objects = [SimpleNamespace(id='x', type='no_such_shape', values=[1.0])]
    with pytest.raises(ConfigError, match='unknown shape type'):
        inputs(NOW, js, fs, cs)
    cs.objects = [SimpleNamespace(id='x', type='disc', values=[0.0, float('nan'), 0.01])]
    with pytest.raises(ConfigError, match='finite'):
        inputs(NOW, js, fs, cs)


def test_joint_arrays_are_read_by_name():
    js, fs, cs = _msgs(NOW)
    ref = inputs(NOW, js, fs, cs)
    js.name, js.position, js.velocity = ['joint2', 'joint1'], list(Q)[::-1], [0.0, 0.0]
    swapped = inputs(NOW, js, fs, cs)
    assert swapped.q == ref.q and not swapped.fault   # the same physical state
    js.name = ['left', 'right']
    out = Controller().step(inputs(NOW, js, fs, cs))
    assert out.status == STATUS_INVALID and out.torque == (0.0, 0.0)
    assert "joint_states: joint names ['left', 'right']: unknown left, right" in out.reason
