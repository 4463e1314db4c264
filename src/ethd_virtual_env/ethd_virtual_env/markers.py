"""
RViz markers of the scene, the ring, the finger's avatar and the force vectors (frame ``base``).

Namespaces: ``objects`` (one per virtual object, drawn as its shape's
:meth:`~ethd_virtual_env.scene.Shape.marker` says: discs as cylinders, boxes as cubes,
half-planes as a slab 30 mm deep and 120 mm wide behind the boundary, centred on the
boundary's point closest to the ring, so the wall is drawn where the device is), ``ring``
(circle of radius R_r at the ring centre), ``finger`` (circle of the avatar radius at the
estimated finger centre), ``forces`` (from the ring centre: F_t blue, F_e red, each an arrow
and a text label with its magnitude in N).

Heights: everything is in the plane z = 0 of ``base`` but drawn at distinct heights so that
nothing flickers where it overlaps: objects 2 mm thick around z = 0 (``Z_OBJECTS``), the ring at
``Z_RING`` = 3 mm, the finger at ``Z_FINGER`` = 5 mm, the arrows at ``Z_FORCES`` = 7 mm, their
labels at ``Z_LABELS`` = 10 mm.

Arrow lengths are logarithmic so that both forces stay readable (F_t is typically 0.01-0.1 N,
F_e up to 10 N): length = ``arrow_decade`` * log10(1 + |F| / ``force_ref``), by default 10 mm
per decade above 0.01 N (0.02 N: 4.8 mm, 0.1 N: 10 mm, 1 N: 20 mm, 10 N: 30 mm). The length
grows with |F| but is not proportional to it; the label gives the value.

The module imports message packages only (no rclpy); the shapes' geometry comes as plain data
from :mod:`ethd_virtual_env.scene`.
"""

from __future__ import annotations

from functools import cache
import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from ethd_device.device import WORKSPACE_CENTRE
from ethd_virtual_env.scene import MarkerGeometry, Scene

THICKNESS = 0.002  # m, extent of the 2-D shapes along z
Z_OBJECTS = 0.0    # m, centre height of the objects
Z_RING = 0.003     # m
Z_FINGER = 0.005   # m
Z_FORCES = 0.007   # m
Z_LABELS = 0.010   # m
#: segments of the ring's and the finger's outlines
CIRCLE_SEGMENTS = 32
ARROW_DECADE = 0.01  # m of arrow per decade of force
FORCE_REF = 0.01     # N, force at which the arrow is log10(2) decades long
LABEL_HEIGHT = 0.004  # m, text height of the force labels
GREY = (0.6, 0.6, 0.65, 0.6)
GREEN = (0.1, 0.8, 0.2, 1.0)
ORANGE = (1.0, 0.7, 0.1, 1.0)
BLUE = (0.2, 0.4, 1.0, 1.0)
RED = (1.0, 0.2, 0.2, 1.0)

Vec = tuple[float, float]


def _marker(ns: int | str, mid: int, kind: int, stamp: Time, color: tuple) -> Marker:
    m = Marker(ns=str(ns), id=mid, type=kind, action=Marker.ADD)
    m.header.frame_id = 'base'
    m.header.stamp = stamp
    m.color = ColorRGBA(r=color[0], g=color[1], b=color[2], a=color[3])
    m.pose.orientation.w = 1.0
    return m


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


@cache
def _outline(r: float, z: float) -> tuple[Point, ...]:
    """The points of a circle of radius ``r`` round the marker's origin, at height ``z``."""
    return tuple(Point(x=r * math.cos(a), y=r * math.sin(a), z=z)
                 for a in (2 * math.pi * i / CIRCLE_SEGMENTS
                           for i in range(CIRCLE_SEGMENTS + 1)))


def _circle(ns: str, mid: int, stamp: Time, cx: float, cy: float, r: float, z: float,
            color: tuple) -> Marker:
    """
    A circle outline: the cached points of its radius, placed by the marker's pose.

    The points are built once per radius (the radii are parameters): building and sending
    a fresh list of points per marker was most of the virtual environment's CPU.
    """
    m = _marker(ns, mid, Marker.LINE_STRIP, stamp, color)
    m.scale.x = 0.0008
    m.pose.position.x, m.pose.position.y = float(cx), float(cy)
    m.points = list(_outline(float(r), float(z)))
    return m


def arrow_length(magnitude: float, decade: float = ARROW_DECADE,
                 ref: float = FORCE_REF) -> float:
    """
    Drawn length of a force arrow (logarithmic).

    :param magnitude: N, |F|.
    :param decade: m of arrow per decade of force.
    :param ref: N, the force scale (below it the length is nearly linear, decade/ln10/ref m/N).
    :return: m, ``decade * log10(1 + magnitude / ref)``.
    """
    return decade * math.log10(1.0 + magnitude / ref)


def _force(mid: int, label: str, stamp: Time, origin: Vec, f: Vec, decade: float, ref: float,
           color: tuple) -> list[Marker]:
    mag = math.hypot(*f)
    length = arrow_length(mag, decade, ref)
    tip = (origin[0] + length * f[0] / mag, origin[1] + length * f[1] / mag)
    arrow = _marker('forces', mid, Marker.ARROW, stamp, color)
    arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.001, 0.002, min(0.002, 0.5 * length)
    arrow.points = [Point(x=origin[0], y=origin[1], z=Z_FORCES),
                    Point(x=tip[0], y=tip[1], z=Z_FORCES)]
    text = _marker('forces', mid + 2, Marker.TEXT_VIEW_FACING, stamp, color)
    text.pose.position.x, text.pose.position.y, text.pose.position.z = tip[0], tip[1], Z_LABELS
    text.scale.z = LABEL_HEIGHT
    text.text = f'{label} {mag:.3g} N'
    return [arrow, text]


def geometry_marker(geom: MarkerGeometry, mid: int, stamp: Time,
                    color: tuple = GREY) -> Marker:
    """
    The ``objects`` marker of a shape's plain geometry.

    :param geom: from :meth:`~ethd_virtual_env.scene.Shape.marker`.
    :param mid: marker id.
    :param stamp: header stamp.
    :param color: RGBA.
    :return: a CUBE, CYLINDER or TRIANGLE_LIST marker, ``THICKNESS`` thick at ``Z_OBJECTS``.
    :raises ValueError: an unknown geometry kind, or a polygon of fewer than 3 points.
    """
    if geom.kind == 'polygon':
        m = _marker('objects', mid, Marker.TRIANGLE_LIST, stamp, color)
        m.scale.x = m.scale.y = m.scale.z = 1.0
        pts = geom.points
        if len(pts) < 3:
            raise ValueError('marker geometry: a polygon needs at least 3 points')
        mx = sum(p[0] for p in pts) / len(pts)
        my = sum(p[1] for p in pts) / len(pts)
        for a, b in zip(pts, pts[1:] + pts[:1]):
            m.points += [Point(x=float(mx), y=float(my), z=Z_OBJECTS),
                         Point(x=float(a[0]), y=float(a[1]), z=Z_OBJECTS),
                         Point(x=float(b[0]), y=float(b[1]), z=Z_OBJECTS)]
        return m
    kinds = {'cube': Marker.CUBE, 'cylinder': Marker.CYLINDER}
    if geom.kind not in kinds:
        raise ValueError(f"marker geometry: unknown kind '{geom.kind}'")
    m = _marker('objects', mid, kinds[geom.kind], stamp, color)
    m.pose.position.x, m.pose.position.y = float(geom.center[0]), float(geom.center[1])
    m.pose.position.z = Z_OBJECTS
    m.pose.orientation.z = math.sin(0.5 * geom.yaw)
    m.pose.orientation.w = math.cos(0.5 * geom.yaw)
    m.scale.x, m.scale.y, m.scale.z = float(geom.size[0]), float(geom.size[1]), THICKNESS
    return m


def scene_markers(scene: Scene, stamp: Time, near: Vec = WORKSPACE_CENTRE) -> list[Marker]:
    """
    One marker per object.

    :param scene: the scene.
    :param stamp: header stamp.
    :param near: m, where unbounded objects (half-planes) are drawn: around their point
        closest to it (the ring; default the workspace centre).
    :return: the markers, ``text`` = the object id.
    """
    out = []
    for i, obj in enumerate(scene.objects):
        m = geometry_marker(obj.marker(near), i, stamp)
        m.text = obj.id
        out.append(m)
    return out


def state_markers(scene: Scene, stamp: Time, ring: Vec, ring_radius: float, finger: Vec,
                  finger_radius: float, tracking_force: Vec, env_force: Vec, *,
                  arrow_decade: float = ARROW_DECADE,
                  force_ref: float = FORCE_REF) -> MarkerArray:
    """
    The whole picture; NaN poses or forces are left out.

    :param scene: the virtual objects.
    :param stamp: header stamp.
    :param ring: m, ring centre X_r/0.
    :param ring_radius: m, R_r.
    :param finger: m, estimated finger centre.
    :param finger_radius: m, the finger avatar's radius.
    :param tracking_force: N, F_t.
    :param env_force: N, F_e.
    :param arrow_decade: m of arrow per decade of force (see the module docstring).
    :param force_ref: N, the arrows' force scale.
    :return: DELETEALL, then objects, ring, force arrows and labels, finger.
    """
    arr = MarkerArray()
    arr.markers.append(Marker(action=Marker.DELETEALL))
    near = ring if _finite(*ring) else finger if _finite(*finger) else WORKSPACE_CENTRE
    arr.markers.extend(scene_markers(scene, stamp, near))
    if _finite(*ring):
        arr.markers.append(_circle('ring', 0, stamp, ring[0], ring[1], ring_radius, Z_RING,
                                   GREEN))
        for mid, label, f, col in ((0, 'F_t', tracking_force, BLUE),
                                   (1, 'F_e', env_force, RED)):
            if _finite(*f) and math.hypot(*f) > 1e-6:
                arr.markers.extend(_force(mid, label, stamp, ring, f, arrow_decade, force_ref,
                                          col))
    if _finite(*finger):
        arr.markers.append(_circle('finger', 0, stamp, finger[0], finger[1], finger_radius,
                                   Z_FINGER, ORANGE))
    return arr
