"""Distances, normals and closest points of the virtual objects."""

import math

import pytest

from ethd_device.errors import ConfigError
from ethd_virtual_env.scene import Box, Disc, HalfPlane, Scene, scene_from_dict

WALL = HalfPlane('wall', (0.015, 0.0), (-1.0, 0.0))


def test_half_plane_distance_normal_closest_point():
    c = Scene([WALL]).contact(0.0, 0.42, 0.0075)
    assert c.d == pytest.approx(0.0075)
    assert c.d_center == pytest.approx(0.015)
    assert (c.nx, c.ny) == (1.0, 0.0)  # into the object
    assert (c.cx, c.cy) == pytest.approx((0.015, 0.42))


def test_penetration_is_negative():
    assert Scene([WALL]).contact(0.02, 0.0, 0.0075).d == pytest.approx(-0.0125)


def test_disc():
    c = Scene([Disc('d', (0.0, 0.0), 0.01)]).contact(0.03, 0.04, 0.005)
    assert c.d == pytest.approx(0.05 - 0.01 - 0.005)
    assert (c.nx, c.ny) == pytest.approx((-0.6, -0.8))
    assert (c.cx, c.cy) == pytest.approx((0.006, 0.008))


def test_box_outside_corner_and_inside():
    box = Box('b', (0.0, 0.0), (0.02, 0.01))
    c = Scene([box]).contact(0.023, 0.014, 0.0)
    assert c.d == pytest.approx(0.005)
    assert (c.nx, c.ny) == pytest.approx((-0.6, -0.8))
    c = Scene([box]).contact(0.018, 0.005, 0.0)
    assert c.d == pytest.approx(-0.002)
    assert (c.nx, c.ny) == pytest.approx((-1.0, 0.0))  # towards the closest face, outward
    assert (c.cx, c.cy) == pytest.approx((0.02, 0.005))


def test_nearest_object_wins():
    scene = Scene([WALL, Disc('near', (-0.02, 0.0), 0.005)])
    assert scene.contact(-0.01, 0.0, 0.0).object_id == 'near'
    assert scene.contact(0.01, 0.0, 0.0).object_id == 'wall'


def test_empty_scene_and_nan_input():
    assert math.isnan(Scene([]).contact(0.0, 0.0, 0.0).d)
    assert math.isnan(Scene([WALL]).contact(math.nan, 0.0, 0.0).d)


@pytest.mark.parametrize('data,match', [
    ({'objects': [{'type': 'cone'}]}, 'unknown type'),
    ({'objects': [{'type': 'disc', 'center': [0, 0], 'radius': -1}]}, 'radius'),
    ({'objects': [{'type': 'half_plane', 'point': [0, 0], 'normal': [0, 0]}]}, 'normal'),
    ({'objects': [{'type': 'box', 'min': [0, 0], 'max': [0, 1]}]}, 'max must exceed'),
    ({'objects': 3}, 'objects'),
])
def test_bad_scene_is_a_clear_error(data, match):
    with pytest.raises(ConfigError, match=match):
        scene_from_dict(data)
