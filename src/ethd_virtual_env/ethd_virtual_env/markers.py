"""
RViz markers of the scene, the ring, the finger's avatar and the force vectors (frame ``base``).

Namespaces: ``objects`` (one per virtual object: half-planes as a 0.2 m slab behind their
boundary, discs as cylinders, boxes as cubes), ``ring`` (circle of radius R_r at the ring
centre), ``finger`` (disc of the avatar radius at the estimated finger centre), ``forces``
(arrows from the ring centre: F_t blue, F_e red, ``force_scale`` m per N).
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from ethd_virtual_env.scene import Box, Disc, HalfPlane, Scene

SLAB = 0.2        # m, depth and width drawn for a half-plane
THICKNESS = 0.002  # m, extent of the 2-D shapes along z


def _marker(ns: int | str, mid: int, kind: int, stamp: Time, color: tuple) -> Marker:
    m = Marker(ns=str(ns), id=mid, type=kind, action=Marker.ADD)
    m.header.frame_id = 'base'
    m.header.stamp = stamp
    m.color = ColorRGBA(r=color[0], g=color[1], b=color[2], a=color[3])
    m.pose.orientation.w = 1.0
    return m


def _circle(ns: str, mid: int, stamp: Time, cx: float, cy: float, r: float,
            color: tuple) -> Marker:
    m = _marker(ns, mid, Marker.LINE_STRIP, stamp, color)
    m.scale.x = 0.0008
    m.points = [Point(x=cx + r * math.cos(a), y=cy + r * math.sin(a), z=0.0)
                for a in (2 * math.pi * i / 48 for i in range(49))]
    return m


def _arrow(mid: int, stamp: Time, x: float, y: float, fx: float, fy: float, scale: float,
           color: tuple) -> Marker:
    m = _marker('forces', mid, Marker.ARROW, stamp, color)
    m.scale.x, m.scale.y, m.scale.z = 0.001, 0.002, 0.002
    m.points = [Point(x=x, y=y, z=0.0), Point(x=x + scale * fx, y=y + scale * fy, z=0.0)]
    return m


def scene_markers(scene: Scene, stamp: Time) -> list[Marker]:
    """One marker per object."""
    out = []
    grey = (0.6, 0.6, 0.65, 0.6)
    for i, obj in enumerate(scene.objects):
        if isinstance(obj, HalfPlane):
            m = _marker('objects', i, Marker.CUBE, stamp, grey)
            nx, ny = obj.normal
            m.pose.position.x = obj.point[0] - 0.5 * SLAB * nx
            m.pose.position.y = obj.point[1] - 0.5 * SLAB * ny
            yaw = math.atan2(ny, nx)
            m.pose.orientation.z, m.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            m.scale.x, m.scale.y, m.scale.z = SLAB, SLAB, THICKNESS
        elif isinstance(obj, Disc):
            m = _marker('objects', i, Marker.CYLINDER, stamp, grey)
            m.pose.position.x, m.pose.position.y = obj.center
            m.scale.x = m.scale.y = 2 * obj.radius
            m.scale.z = THICKNESS
        elif isinstance(obj, Box):
            m = _marker('objects', i, Marker.CUBE, stamp, grey)
            m.pose.position.x = 0.5 * (obj.min[0] + obj.max[0])
            m.pose.position.y = 0.5 * (obj.min[1] + obj.max[1])
            m.scale.x, m.scale.y = obj.max[0] - obj.min[0], obj.max[1] - obj.min[1]
            m.scale.z = THICKNESS
        else:
            continue
        m.text = obj.id
        out.append(m)
    return out


def state_markers(scene: Scene, stamp: Time, ring: tuple[float, float], ring_radius: float,
                  finger: tuple[float, float], finger_radius: float,
                  tracking_force: tuple[float, float], env_force: tuple[float, float],
                  force_scale: float = 0.01) -> MarkerArray:
    """The whole picture; NaN poses or forces are left out."""
    arr = MarkerArray()
    delete = Marker(action=Marker.DELETEALL)
    arr.markers.append(delete)
    arr.markers.extend(scene_markers(scene, stamp))
    if all(math.isfinite(v) for v in ring):
        arr.markers.append(_circle('ring', 0, stamp, ring[0], ring[1], ring_radius,
                                   (0.1, 0.8, 0.2, 1.0)))
        for mid, f, col in ((0, tracking_force, (0.2, 0.4, 1.0, 1.0)),
                            (1, env_force, (1.0, 0.2, 0.2, 1.0))):
            if all(math.isfinite(v) for v in f) and math.hypot(*f) > 1e-6:
                arr.markers.append(_arrow(mid, stamp, ring[0], ring[1], f[0], f[1],
                                          force_scale, col))
    if all(math.isfinite(v) for v in finger):
        arr.markers.append(_circle('finger', 0, stamp, finger[0], finger[1], finger_radius,
                                   (1.0, 0.7, 0.1, 1.0)))
    return arr
