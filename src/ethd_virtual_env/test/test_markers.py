"""RViz markers: the wall drawn where the device is, distinct heights, readable force arrows."""

import math
from pathlib import Path

from builtin_interfaces.msg import Time
import pytest
from visualization_msgs.msg import Marker

from ethd_device.device import WORKSPACE_CENTRE
from ethd_virtual_env.markers import (
    THICKNESS,
    Z_FINGER,
    Z_FORCES,
    Z_OBJECTS,
    Z_RING,
    arrow_length,
    geometry_marker,
    scene_markers,
    state_markers,
)
from ethd_virtual_env.scene import MarkerGeometry, load_scene, scene_from_dict

WALL = scene_from_dict({'objects': [
    {'id': 'wall', 'type': 'half_plane', 'point': [0.015, 0.0], 'normal': [-1.0, 0.0]}]})
NAN2 = (math.nan, math.nan)
STAMP = Time(sec=1, nanosec=0)


def picture(ring=(0.0045, 0.42), finger=(0.009, 0.42), ft=(0.05, 0.0), fe=(-8.3, 0.0),
            scene=WALL):
    # positionally, as the virtual_env node calls it
    arr = state_markers(scene, STAMP, ring, 0.012, finger, 0.0075, ft, fe)
    return {(m.ns, m.id): m for m in arr.markers if m.ns}, arr


def test_wall_is_drawn_at_the_ring():
    ms, _ = picture()
    wall = ms[('objects', 0)]
    assert wall.type == Marker.CUBE and wall.text == 'wall' and wall.header.frame_id == 'base'
    c = (wall.pose.position.x, wall.pose.position.y)
    assert math.dist(c, (0.0045, 0.42)) < 0.03  # today's slab was 0.32 m away
    # a slab behind the boundary x = 15 mm, across the ring's height
    yaw = 2 * math.atan2(wall.pose.orientation.z, wall.pose.orientation.w)
    half_x = 0.5 * abs(wall.scale.x * math.cos(yaw)) + 0.5 * abs(wall.scale.y * math.sin(yaw))
    half_y = 0.5 * abs(wall.scale.x * math.sin(yaw)) + 0.5 * abs(wall.scale.y * math.cos(yaw))
    assert c[0] - half_x == pytest.approx(0.015)  # its face is the boundary
    assert c[1] - half_y < 0.42 - 0.03 and c[1] + half_y > 0.42 + 0.03
    assert wall.scale.z == THICKNESS


def test_wall_follows_the_ring_along_the_boundary():
    ms, _ = picture(ring=(-0.02, 0.45))
    wall = ms[('objects', 0)]
    assert wall.pose.position.y == pytest.approx(0.45)
    assert wall.pose.position.x > 0.015  # behind the boundary, in the object


def test_wall_without_ring_is_drawn_at_the_finger_or_the_workspace():
    ms, _ = picture(ring=NAN2, finger=(0.0, 0.40))
    assert ms[('objects', 0)].pose.position.y == pytest.approx(0.40)
    ms, _ = picture(ring=NAN2, finger=NAN2)
    assert ms[('objects', 0)].pose.position.y == pytest.approx(WORKSPACE_CENTRE[1])
    assert ('ring', 0) not in ms and ('finger', 0) not in ms and ('forces', 0) not in ms


def test_paper_wall_scene_file():
    scene = load_scene(Path(__file__).resolve().parents[1] / 'config' / 'paper_wall.yaml')
    (m,) = scene_markers(scene, STAMP, (0.0, 0.42))
    assert m.pose.position.x == pytest.approx(0.015 + 0.015)  # 30 mm slab behind x = 15 mm
    assert m.pose.position.y == pytest.approx(0.42)


def test_ring_finger_objects_forces_at_distinct_heights():
    ms, _ = picture()
    ring_z = {p.z for p in ms[('ring', 0)].points}
    finger_z = {p.z for p in ms[('finger', 0)].points}
    arrow_z = {p.z for k in (('forces', 0), ('forces', 1)) for p in ms[k].points}
    assert ring_z == {Z_RING} and finger_z == {Z_FINGER} and arrow_z == {Z_FORCES}
    assert len({Z_RING, Z_FINGER, Z_FORCES}) == 3
    wall = ms[('objects', 0)]
    top = wall.pose.position.z + 0.5 * wall.scale.z
    assert wall.pose.position.z == Z_OBJECTS
    assert top < min(Z_RING, Z_FINGER, Z_FORCES)
    # the strips are further apart than their line width
    assert abs(Z_RING - Z_FINGER) > ms[('ring', 0)].scale.x


def _length(m):
    a, b = m.points
    return math.hypot(b.x - a.x, b.y - a.y)


def test_both_force_arrows_readable():
    ms, _ = picture(ft=(0.05, 0.0), fe=(-8.3, 0.0))
    ft, fe = _length(ms[('forces', 0)]), _length(ms[('forces', 1)])
    assert 0.005 < ft < fe < 0.04  # both visible next to the 12 mm ring, F_e longer
    assert fe / ft < 5  # linear would be 166
    # directions are the forces'
    a = ms[('forces', 1)].points
    assert a[1].x < a[0].x and a[1].y == pytest.approx(a[0].y)
    assert ms[('forces', 0)].color.b == 1.0 and ms[('forces', 1)].color.r == 1.0
    # magnitudes as text at the tips
    assert ms[('forces', 2)].type == Marker.TEXT_VIEW_FACING
    assert ms[('forces', 2)].text == 'F_t 0.05 N' and ms[('forces', 3)].text == 'F_e 8.3 N'
    assert ms[('forces', 3)].pose.position.x == pytest.approx(a[1].x)


def test_arrow_length_is_logarithmic_and_monotonic():
    assert arrow_length(0.0) == 0.0
    assert arrow_length(0.09) == pytest.approx(0.01)  # one decade above FORCE_REF
    assert arrow_length(0.99) == pytest.approx(0.02)
    lengths = [arrow_length(f) for f in (1e-4, 1e-3, 0.01, 0.1, 1.0, 10.0)]
    assert lengths == sorted(lengths)
    assert arrow_length(1.0, decade=0.02) == pytest.approx(2 * arrow_length(1.0))


def test_arrow_scale_is_a_keyword():
    arr = state_markers(WALL, STAMP, (0.0, 0.42), 0.012, (0.0, 0.42), 0.0075, (0.05, 0.0),
                        (0.0, 0.0), arrow_decade=0.02)
    (arrow,) = [m for m in arr.markers if m.ns == 'forces' and m.type == Marker.ARROW]
    assert _length(arrow) == pytest.approx(arrow_length(0.05, decade=0.02))


def test_zero_or_nan_force_has_no_arrow():
    ms, _ = picture(ft=(0.0, 0.0), fe=NAN2)
    assert not [k for k in ms if k[0] == 'forces']


def test_disc_box_and_polygon_markers():
    scene = scene_from_dict({'objects': [
        {'id': 'd', 'type': 'disc', 'center': [0.01, 0.4], 'radius': 0.005},
        {'id': 'b', 'type': 'box', 'min': [0.0, 0.3], 'max': [0.02, 0.31]}]})
    d, b = scene_markers(scene, STAMP)
    assert d.type == Marker.CYLINDER and (d.scale.x, d.scale.y) == (0.01, 0.01)
    assert (d.pose.position.x, d.pose.position.y) == (0.01, 0.4)
    assert b.type == Marker.CUBE and (b.scale.x, b.scale.y) == pytest.approx((0.02, 0.01))
    assert (b.pose.position.x, b.pose.position.y) == pytest.approx((0.01, 0.305))
    sq = MarkerGeometry('polygon', points=((0, 0), (1, 0), (1, 1), (0, 1)))
    m = geometry_marker(sq, 7, STAMP)
    assert m.type == Marker.TRIANGLE_LIST and len(m.points) == 12
    with pytest.raises(ValueError, match='unknown kind'):
        geometry_marker(MarkerGeometry('sphere'), 0, STAMP)
    with pytest.raises(ValueError, match='3 points'):
        geometry_marker(MarkerGeometry('polygon', points=((0, 0), (1, 0))), 0, STAMP)


def test_first_marker_clears_the_old_picture():
    _, arr = picture()
    assert arr.markers[0].action == Marker.DELETEALL
