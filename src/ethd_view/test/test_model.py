"""The view's data model: schema columns of messages, snapshots, gains, the ring buffer."""

import math

import numpy as np
import pytest

from ethd_bag.schema import CONTROLLER_STATE
from ethd_bag.typestore import typestore
from ethd_ros.wire import M, header, point, vec
from ethd_view.model import (
    STATUS_NAMES,
    History,
    LiveData,
    Snapshot,
    gain,
    nice_ceiling,
    state_columns,
    truth_columns,
    window,
)


def _state(t_ns=0, mode='smooth', status=0, beta=0.4, ring=(0.01, 0.42)):
    return M.ControllerState(
        header=header(t_ns, 'base'), seq=0, mode=mode, status=status, status_reason='',
        beta=beta, switch_gain=math.nan, d_finger=0.0, d_ring=0.0, delta_x=vec(0, 0),
        tracking_force=vec(0.03, -0.04), env_force=vec(-2.0, 0.0),
        ring_position=point(*ring), finger_position=point(0.011, 0.421),
        torque=np.array([0.1, 0.2]), saturated=False, loop_delay=0.0015, delay_bound=0.0047,
        finger_radius_used=0.0075, finger_radius_estimate=math.nan,
        finger_radius_confidence=0.0, finger_radius_weight=0.0, finger_radius_status='',
        port_power=0.0, port_energy=0.0, passivity=0, passivity_damping=0.0,
        passivity_reason='', d_finger_center=0.02, d_ring_center=0.02,
        normal=vec(1, 0), normal_ring=vec(1, 0), closest_point=point(0.03, 0.42),
        closest_point_ring=point(0.03, 0.42), object_id='wall', object_id_ring='wall',
        finger_velocity=vec(0, 0), measurement_age=0.001, ring_radius=0.012)


def test_status_names_are_the_message_constants():
    consts = {name: value for name, _, value in
              typestore().fielddefs[CONTROLLER_STATE.msgtype][0]}
    assert STATUS_NAMES == {consts['STATUS_OK']: 'OK', consts['STATUS_STALE']: 'STALE',
                            consts['STATUS_INVALID']: 'INVALID', consts['STATUS_TIMING']: 'TIMING'}


def test_state_columns_by_schema_paths_and_snapshot():
    cols = state_columns(_state())
    assert cols['ring_x'] == pytest.approx(0.01) and cols['fe_x'] == -2.0
    assert cols['mode'] == 'smooth' and cols['status'] == 0
    truth = M.FingerTruth(header=header(0, 'base'), seq=0, position=point(0.012, 0.42),
                          velocity=vec(0, 0), radius=0.0075, contact_force=vec(0, 0),
                          position_ring=point(0, 0), ring_position=point(0, 0),
                          reference=point(0, 0))
    snap = Snapshot.from_columns(1.5, {**cols, **truth_columns(truth)})
    assert snap.ring == pytest.approx((0.01, 0.42))
    assert snap.finger == pytest.approx((0.011, 0.421))
    assert snap.truth == pytest.approx((0.012, 0.42)) and snap.truth_radius == 0.0075
    assert snap.ft == pytest.approx((0.03, -0.04)) and math.isnan(snap.finger_radius)
    assert snap.status_name == 'OK' and snap.gain == (0.4, 'β')
    assert Snapshot(t=0.0).status_name == 'no data'
    assert Snapshot.from_columns(0, {'status': 7.0}).status_name == '?'


def test_gain_follows_the_mode():
    assert gain('smooth', 0.3, math.nan) == (0.3, 'β')
    assert gain('switch', math.nan, 0.9) == (0.9, 'S')
    assert gain('', 0.5, math.nan) == (0.5, 'β')
    assert gain('', math.nan, 0.5) == (0.5, 'S')


def test_history_ring_buffer_window_and_restart():
    h = History(capacity=100)
    for k in range(250):
        h.append(k * 0.01, (0.3, 0.4), (k, 0.0), 1.0)
    a = h.arrays()
    assert len(h) == 100 and a.shape == (4, 100)
    assert a[0, 0] == pytest.approx(1.5) and a[0, -1] == pytest.approx(2.49)
    assert np.all(np.diff(a[0]) > 0) and np.allclose(a[1], 0.5)
    s = h.series(2.49, 0.505)
    assert s.dt[0] == pytest.approx(-0.5) and s.dt[-1] == pytest.approx(0.0)
    assert len(s.dt) == 51 and s.fe[-1] == pytest.approx(249)
    assert len(h.series(2.49, 10.0, max_points=20).dt) <= 20
    h.append(0.0, (0, 0), (0, 0), 0.0)   # time went back: a new run
    assert len(h) == 1
    with pytest.raises(ValueError):
        History(capacity=1)


def test_window_bounds():
    t = np.arange(10.0)
    s = window(t, t, t, t, now=5.0, span=2.0, max_points=100)
    assert list(s.dt) == [-2.0, -1.0, 0.0]
    assert len(window(t, t, t, t, now=-5.0, span=2.0, max_points=100).dt) == 0


def test_nice_ceiling():
    assert nice_ceiling(0.0, 0.05) == 0.05
    assert nice_ceiling(math.nan, 0.05) == 0.05
    assert nice_ceiling(0.12) == pytest.approx(0.2)
    assert nice_ceiling(3.0) == pytest.approx(5.0)
    assert nice_ceiling(9.1) == pytest.approx(10.0)
    assert nice_ceiling(10.0) == pytest.approx(10.0)


def test_live_data_frames_and_restart():
    d = LiveData(capacity=1000)
    snap, series = d.frame(10.0)
    assert not d.has_data and math.isnan(snap.t) and len(series.dt) == 0
    for k in range(100):
        d.add_state(100.0 + k * 0.001, state_columns(_state(ring=(0.001 * k, 0.42))))
    d.set_latest({'true_x': 0.02, 'true_y': 0.42, 'true_radius': 0.0075})
    snap, series = d.frame(10.0)
    assert d.has_data and snap.t == pytest.approx(0.099)
    assert snap.ring[0] == pytest.approx(0.099) and snap.truth == (0.02, 0.42)
    assert len(series.dt) == 100 and series.fe[0] == pytest.approx(2.0)
    assert series.ft[0] == pytest.approx(0.05) and series.gain[0] == pytest.approx(0.4)
    d.add_state(50.0, state_columns(_state()))   # stamps went back: a new run
    snap, series = d.frame(10.0)
    assert snap.t == 0.0 and len(series.dt) == 1
