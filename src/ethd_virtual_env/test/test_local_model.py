"""The local model of the scene: wire form of every shape, reach, exactness, the ramp."""

from __future__ import annotations

import math

import pytest

from ethd_device.errors import ConfigError
from ethd_sim.scenario import load_scenario
from ethd_virtual_env.local_model import (
    DEFAULT_REACH,
    LocalModel,
    build_model,
    model_error,
    model_from_wire,
)
from ethd_virtual_env.scene import (
    Disc,
    HalfPlane,
    Hole,
    Scene,
    get_shape,
    scene_from_dict,
    shape_types,
)

SAMPLES = {
    'half_plane': HalfPlane('w', (0.015, 0.4), (-1.0, 0.0)),
    'disc': Disc('d', (0.03, 0.41), 0.01),
    'hole': Hole('h', (0.0, 0.42), 0.02),
}
#: several objects spread over the workspace, corners blended: the reach must leave the far
#: ones out and still be exact
SPREAD = scene_from_dict({'blend_radius': 0.01, 'objects': [
    {'id': 'right', 'type': 'half_plane', 'point': [0.05, 0.42], 'normal': [-1, 0]},
    {'id': 'floor', 'type': 'half_plane', 'point': [0.0, 0.33], 'normal': [0, 1]},
    {'id': 'disc', 'type': 'disc', 'center': [-0.04, 0.45], 'radius': 0.01},
    {'id': 'box', 'type': 'box', 'min': [0.0, 0.47], 'max': [0.02, 0.49]},
    {'id': 'far', 'type': 'disc', 'center': [-0.1, 0.3], 'radius': 0.005},
]})


@pytest.mark.parametrize('kind', shape_types())
def test_every_shape_round_trips_its_wire_form(kind):
    scn = load_scenario('fig09_switch')
    obj = SAMPLES.get(kind) or next((o for o in SPREAD.objects if o.type_name == kind), None) \
        or next(o for o in scn.scene.objects if o.type_name == kind)
    back = get_shape(kind).from_values(obj.id, obj.to_values())
    assert back == obj


def test_wire_values_that_do_not_fit_are_refused():
    with pytest.raises(ConfigError, match='do not fit'):
        Disc.from_values('d', [0.0, 0.4])
    with pytest.raises(ConfigError, match='finite'):
        Disc.from_values('d', [0.0, math.inf, 0.01])


def test_near_keeps_the_objects_within_reach_in_scene_order():
    # from (30, 420) mm: the right wall 20 mm away, the box 51 mm, the disc 66 mm
    near = SPREAD.near([(0.03, 0.42)], 0.03)
    assert [o.id for o in near.objects] == ['right']
    near = SPREAD.near([(0.03, 0.42), (-0.02, 0.45)], 0.03)  # a second point near the disc
    assert [o.id for o in near.objects] == ['right', 'disc', 'box']
    assert near.blend_radius == SPREAD.blend_radius
    assert SPREAD.near([(math.nan, math.nan)], 0.03).objects == []


@pytest.mark.parametrize('name', ['fig09_switch', 'slide_wall_switch', 'disc_outside_smooth',
                                  'disc_inside_smooth', 'corner_smooth'])
def test_the_model_adds_no_error_on_the_scenes_at_the_paper_speed(name):
    # 0.45 m/s (the paper's fastest finger) for 20 ms, the stale limit of a model: 9 mm
    err = model_error(load_scenario(name).scene, horizon=0.02, spacing=0.006, directions=8)
    assert err['comparisons'] > 1000 and err['left_out'] == 0
    assert err['max_distance_error_m'] <= 5e-5 and err['max_normal_error'] <= 1e-9
    assert err['max_distance_error_m'] == 0.0


def test_the_model_adds_no_error_among_spread_objects():
    err = model_error(SPREAD, horizon=0.02, spacing=0.008, directions=8)
    assert err['comparisons'] > 1000 and err['left_out'] == 0
    # the blend folded over fewer objects: equal but for the last bit of a normalisation
    assert err['max_distance_error_m'] == 0.0 and err['max_normal_error'] <= 1e-12


def test_a_reach_too_short_is_seen():
    # the check can fail: a reach below the laws' range leaves objects out
    err = model_error(SPREAD, horizon=0.02, reach=0.008, spacing=0.008, directions=8)
    assert err['left_out'] > 0


def test_ramp_of_a_scene_change():
    wall = Scene([HalfPlane('w', (0.0, 0.0), (-1.0, 0.0))])
    m = build_model(wall, 1.0, (0.001, 0.0), (0.001, 0.0), DEFAULT_REACH, 1, (0.0, 5.0),
                    0.0075, 0.012)
    assert m.scale_at(1.0) == 0.0 and m.scale_at(1.1) == pytest.approx(0.5)
    assert m.scale_at(2.0) == 1.0
    cf, _ = m.contacts(1.1, (0.001, 0.0), (0.001, 0.0))
    full = wall.contact(0.001, 0.0, 0.0075)
    assert cf.d == pytest.approx(0.5 * full.d)   # half the penetration while ramping


def test_model_from_wire_refuses_unknown_types():
    with pytest.raises(KeyError):
        model_from_wire(0.0, [('x', 'no_such_shape', [1.0])], 0.0, 0.06, 0, 1.0, 0.0, 0.0, 0.0)
    m = model_from_wire(0.0, [('d', 'disc', [0.0, 0.4, 0.01])], 0.0, 0.06, 0, 1.0, 0.0, 0.0,
                        0.012)
    assert isinstance(m, LocalModel) and m.scene.objects[0] == Disc('d', (0.0, 0.4), 0.01)
