"""
A 2-D scene of virtual objects and the distances of circular avatars to it.

Conventions: for an avatar of radius R centred at p, ``d`` is the signed distance from its
periphery to the nearest object (> 0 in free space, < 0 penetrating), ``n`` is the unit vector
from the avatar's centre towards the object's closest point (into the object), and ``closest``
is that point. Each object has a signed distance function s(p) and outward gradient g(p); then
d = s(p) - R, n = -g, closest = p - s(p) g. The nearest object wins.

Shapes by name: every shape is one class registered with ``@register_shape('<type>')``; it
parses its own scene-file entry (:meth:`Shape.from_dict`), writes it back
(:meth:`Shape.to_dict`), answers :meth:`Shape.sdf`, and says how it is drawn
(:meth:`Shape.marker`, plain data that ``markers.py`` turns into an RViz marker; no ROS import
here). Adding a shape is one such class (here or in any imported module) plus its test.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from functools import cache
import math
import os
from pathlib import Path
import stat
from typing import Any, ClassVar, NamedTuple, TypeVar, get_args, get_origin, get_type_hints

from ethd_device.errors import ConfigError
from ethd_device.safe_yaml import safe_yaml

Vec = tuple[float, float]


class Contact(NamedTuple):
    """Distance of an avatar to the scene."""

    d: float            # m, periphery distance (NaN when the scene is empty)
    d_center: float     # m, centre distance
    nx: float           # unit, into the object
    ny: float
    cx: float           # m, closest point
    cy: float
    object_id: str


NO_CONTACT = Contact(math.nan, math.nan, 0.0, 0.0, math.nan, math.nan, '')
#: bytes, the largest scene file read: a scene of the most objects fits in a tenth of it
MAX_SCENE_BYTES = 64 * 1024
#: objects in one scene: every tick computes the distance of two avatars to each of them, and
#: at 1 kHz 64 objects take about 0.3 ms of the 1 ms budget (measured by ``ethd bench``)
MAX_SCENE_OBJECTS = 64

#: m, inclusive range of a scene's ``blend_radius`` (0: off; 50 mm rounds any corner the ring
#: of 12 mm radius can reach into)
BLEND_RADIUS_RANGE = (0.0, 0.05)
#: below this length the blended gradient (a mix of unit normals) gives no direction
BLEND_MIN_GRADIENT = 1e-6

#: values in a scene file's data (aliases counted at every use): a scene of the most objects
#: with every key holds under a thousand
MAX_SCENE_VALUES = 10_000
#: characters of an object's id (it goes into every ContactState and ControllerState)
MAX_ID_LENGTH = 64

#: kinds of :class:`MarkerGeometry`
MARKER_KINDS = ('cube', 'cylinder', 'polygon')


class MarkerGeometry(NamedTuple):
    """
    How a shape is drawn, as plain data, in the base frame (the z extent is the drawer's).

    ``cube``: a rectangle of ``size`` centred at ``center``, turned by ``yaw`` about z;
    ``cylinder``: an ellipse (a disc when the sizes are equal) of diameters ``size``;
    ``polygon``: the filled polygon ``points`` (star-shaped around their mean, e.g. convex).
    """

    kind: str                       # one of MARKER_KINDS
    center: Vec = (0.0, 0.0)        # m
    size: Vec = (0.0, 0.0)          # m, full extents along the shape's own x and y
    yaw: float = 0.0                # rad, about z
    points: tuple[Vec, ...] = ()    # m, polygon vertices


class Shape:
    """
    Base class of a scene object: an id, a signed distance function, parsing and drawing.

    Subclasses are frozen dataclasses whose first field is ``id``, registered with
    :func:`register_shape`; the default :meth:`to_dict` writes every dataclass field (tuples as
    lists) after ``id`` and ``type``.
    """

    #: the ``type`` of the scene-file entry (set by :func:`register_shape`)
    type_name: ClassVar[str] = ''
    id: str

    @classmethod
    def from_dict(cls, oid: str, data: dict[str, Any], where: str) -> Shape:
        """
        Parse and check one scene-file entry.

        :param oid: the object's id.
        :param data: the entry (``type``, ``id`` and the shape's own keys).
        :param where: the entry's place, for messages (``scene.objects[2]``).
        :return: the shape.
        :raises ConfigError: naming the bad key.
        """
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        """
        The scene-file entry of this shape.

        :return: ``{'id': ..., 'type': ..., <fields>}``, plain data (lists, floats).
        """
        out: dict[str, Any] = {'id': self.id, 'type': self.type_name}
        for f in fields(self):  # type: ignore[arg-type]
            if f.name != 'id':
                v = getattr(self, f.name)
                out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    def to_values(self) -> list[float]:
        """
        The shape's fields after ``id`` as one flat list of numbers (the wire form).

        The default flattens every dataclass field in declaration order (a tuple field gives
        its elements, a number itself); a shape with other kinds of fields overrides this and
        :meth:`from_values`.
        """
        out: list[float] = []
        for f in fields(self):  # type: ignore[arg-type]
            if f.name != 'id':
                v = getattr(self, f.name)
                out.extend(float(e) for e in v) if isinstance(v, tuple) else \
                    out.append(float(v))
        return out

    @classmethod
    def from_values(cls, oid: str, values: list[float] | tuple[float, ...]) -> Shape:
        """
        The shape of :meth:`to_values`' numbers.

        :raises ConfigError: the count of numbers does not match the shape's fields, or one
            is not finite.
        """
        hints = _hints(cls)
        args: list[Any] = []
        i = 0
        vals = [float(v) for v in values]
        if not all(math.isfinite(v) for v in vals):
            raise ConfigError(f"{cls.type_name} '{oid}': values must be finite")
        for f in fields(cls):  # type: ignore[arg-type]
            if f.name == 'id':
                continue
            hint = hints[f.name]
            n = len(get_args(hint)) if get_origin(hint) is tuple else 1
            if i + n > len(vals):
                break
            args.append(tuple(vals[i:i + n]) if n > 1 or get_origin(hint) is tuple
                        else vals[i])
            i += n
        if i != len(vals) or len(args) != len(fields(cls)) - 1:  # type: ignore[arg-type]
            raise ConfigError(f"{cls.type_name} '{oid}': {len(vals)} values do not fit its "
                              'fields')
        return cls(oid, *args)

    def sdf(self, x: float, y: float) -> tuple[float, float, float]:
        """
        Signed distance of (x, y) and the outward unit gradient there.

        :return: (s, gx, gy): s > 0 outside, g points away from the object.
        """
        raise NotImplementedError

    def marker(self, near: Vec) -> MarkerGeometry:
        """
        How to draw the shape; an unbounded shape is drawn as a finite piece near ``near``.

        :param near: m, the point the drawing should be around (the ring, or the workspace).
        :return: plain marker geometry.
        """
        raise NotImplementedError


#: kept for code that types objects by the old name
SceneObject = Shape


@cache
def _hints(cls: type) -> dict[str, Any]:
    """A shape class's field types (resolved once: the controller decodes models at 300 Hz)."""
    return get_type_hints(cls)

S = TypeVar('S', bound=type[Shape])
_SHAPES: dict[str, type[Shape]] = {}


def register_shape(type_name: str) -> Callable[[S], S]:
    """
    Class decorator: register a shape under the scene-file ``type`` ``type_name``.

    :param type_name: e.g. ``'half_plane'``.
    :return: the decorator (it sets ``cls.type_name`` and returns the class).
    :raises ValueError: the name is empty or taken by another class, or not a Shape.
    """
    if not type_name or not isinstance(type_name, str):
        raise ValueError('register_shape: a non-empty type name is needed')

    def deco(cls: S) -> S:
        if not (isinstance(cls, type) and issubclass(cls, Shape)):
            raise ValueError(f'register_shape: {cls!r} is not a Shape subclass')
        old = _SHAPES.get(type_name)
        if old is not None and old is not cls:
            raise ValueError(f"register_shape: '{type_name}' is already "
                             f'{old.__module__}.{old.__name__}')
        cls.type_name = type_name
        _SHAPES[type_name] = cls
        return cls
    return deco


def unregister_shape(type_name: str) -> None:
    """
    Remove a registered shape (for tests and plug-ins); unknown names are ignored.

    :param type_name: the shape's scene-file type.
    """
    _SHAPES.pop(type_name, None)


def shape_types() -> tuple[str, ...]:
    """
    The registered scene-file types, in registration order.

    :return: e.g. ``('half_plane', 'disc', 'box')``.
    """
    return tuple(_SHAPES)


def get_shape(type_name: str) -> type[Shape]:
    """
    The shape class of a scene-file type.

    :param type_name: e.g. ``'disc'``.
    :return: its class.
    :raises KeyError: no such type.
    """
    return _SHAPES[type_name]


# --- helpers for from_dict -----------------------------------------------------------------
def read_vec(obj: dict[str, Any], key: str, where: str) -> Vec:
    """
    A finite 2-vector entry.

    :param obj: the scene-file entry.
    :param key: the key to read.
    :param where: the entry's place, for messages.
    :return: (x, y).
    :raises ConfigError: missing, not two numbers, or not finite.
    """
    try:
        v = obj[key]
        x, y = float(v[0]), float(v[1])
    except (KeyError, TypeError, ValueError, IndexError):
        raise ConfigError(f'{where}.{key}: expected a list of two numbers') from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ConfigError(f'{where}.{key}: must be finite')
    return x, y


def read_unit(obj: dict[str, Any], key: str, where: str) -> Vec:
    """
    A direction entry, normalised.

    :param obj: the scene-file entry.
    :param key: the key to read.
    :param where: the entry's place, for messages.
    :return: the unit vector.
    :raises ConfigError: as :func:`read_vec`, or zero.
    """
    x, y = read_vec(obj, key, where)
    n = math.hypot(x, y)
    if not (n > 0 and math.isfinite(n)):
        raise ConfigError(f'{where}.{key}: vector must be finite and non-zero')
    return x / n, y / n


def read_positive(obj: dict[str, Any], key: str, where: str) -> float:
    """
    A finite number > 0.

    :param obj: the scene-file entry.
    :param key: the key to read.
    :param where: the entry's place, for messages.
    :return: the number, as float.
    :raises ConfigError: missing, not a number, not finite or not > 0.
    """
    r = obj.get(key)
    if isinstance(r, bool) or not isinstance(r, (int, float)) or not r > 0 or \
            not math.isfinite(r):
        raise ConfigError(f'{where}.{key}: expected a number > 0')
    return float(r)


# --- the built-in shapes -------------------------------------------------------------------
@register_shape('half_plane')
@dataclass(frozen=True)
class HalfPlane(Shape):
    """Everything behind a line: the object is {p : (p - point) . normal <= 0}."""

    id: str
    point: Vec
    normal: Vec  # outward (towards free space), unit

    #: m, extent drawn along the boundary and behind it (around the point nearest ``near``)
    DRAW_WIDTH: ClassVar[float] = 0.12
    DRAW_DEPTH: ClassVar[float] = 0.03

    @classmethod
    def from_dict(cls, oid: str, data: dict[str, Any], where: str) -> HalfPlane:
        """``point``, ``normal`` (outward, towards free space; normalised)."""
        return cls(oid, read_vec(data, 'point', where), read_unit(data, 'normal', where))

    def sdf(self, x: float, y: float) -> tuple[float, float, float]:
        """Signed distance and outward normal."""
        nx, ny = self.normal
        return (x - self.point[0]) * nx + (y - self.point[1]) * ny, nx, ny

    def marker(self, near: Vec) -> MarkerGeometry:
        """A slab behind the boundary, centred on the boundary's point closest to ``near``."""
        s, nx, ny = self.sdf(*near)
        bx, by = near[0] - s * nx, near[1] - s * ny  # closest boundary point
        h = 0.5 * self.DRAW_DEPTH
        return MarkerGeometry('cube', (bx - h * nx, by - h * ny),
                              (self.DRAW_DEPTH, self.DRAW_WIDTH), math.atan2(ny, nx))


@register_shape('disc')
@dataclass(frozen=True)
class Disc(Shape):
    """A solid disc."""

    id: str
    center: Vec
    radius: float

    @classmethod
    def from_dict(cls, oid: str, data: dict[str, Any], where: str) -> Disc:
        """``center``, ``radius`` (> 0)."""
        r = read_positive(data, 'radius', where)
        return cls(oid, read_vec(data, 'center', where), r)

    def sdf(self, x: float, y: float) -> tuple[float, float, float]:
        """Signed distance and outward normal."""
        dx, dy = x - self.center[0], y - self.center[1]
        r = math.hypot(dx, dy)
        if r < 1e-15:
            return -self.radius, 1.0, 0.0
        return r - self.radius, dx / r, dy / r

    def marker(self, near: Vec) -> MarkerGeometry:
        """A cylinder of the disc's diameter."""
        return MarkerGeometry('cylinder', self.center, (2 * self.radius, 2 * self.radius))


@register_shape('box')
@dataclass(frozen=True)
class Box(Shape):
    """A solid axis-aligned box."""

    id: str
    min: Vec
    max: Vec

    @classmethod
    def from_dict(cls, oid: str, data: dict[str, Any], where: str) -> Box:
        """``min``, ``max`` corners (max > min on both axes)."""
        lo, hi = read_vec(data, 'min', where), read_vec(data, 'max', where)
        if not (hi[0] > lo[0] and hi[1] > lo[1]):
            raise ConfigError(f'{where}: max must exceed min on both axes')
        return cls(oid, lo, hi)

    def sdf(self, x: float, y: float) -> tuple[float, float, float]:
        """Signed distance and outward normal (exact, also inside)."""
        cx, cy = 0.5 * (self.min[0] + self.max[0]), 0.5 * (self.min[1] + self.max[1])
        hx, hy = 0.5 * (self.max[0] - self.min[0]), 0.5 * (self.max[1] - self.min[1])
        qx, qy = abs(x - cx) - hx, abs(y - cy) - hy
        sx, sy = math.copysign(1.0, x - cx), math.copysign(1.0, y - cy)
        if qx > 0 or qy > 0:
            ox, oy = max(qx, 0.0), max(qy, 0.0)
            r = math.hypot(ox, oy)
            return r, sx * ox / r, sy * oy / r
        if qx > qy:
            return qx, sx, 0.0
        return qy, 0.0, sy

    def marker(self, near: Vec) -> MarkerGeometry:
        """A cube of the box's extents."""
        return MarkerGeometry('cube', (0.5 * (self.min[0] + self.max[0]),
                                       0.5 * (self.min[1] + self.max[1])),
                              (self.max[0] - self.min[0], self.max[1] - self.min[1]))


@register_shape('hole')
@dataclass(frozen=True)
class Hole(Shape):
    """A circular cavity: the object is everything outside the circle, free space inside."""

    id: str
    center: Vec
    radius: float

    #: m, extent drawn along the boundary and behind it (around the point nearest ``near``)
    DRAW_DEPTH: ClassVar[float] = 0.01

    @classmethod
    def from_dict(cls, oid: str, data: dict[str, Any], where: str) -> Hole:
        """``center``, ``radius`` (> 0) of the free circle."""
        r = read_positive(data, 'radius', where)
        return cls(oid, read_vec(data, 'center', where), r)

    def sdf(self, x: float, y: float) -> tuple[float, float, float]:
        """Signed distance (> 0 inside the circle) and outward normal (towards the centre)."""
        dx, dy = x - self.center[0], y - self.center[1]
        r = math.hypot(dx, dy)
        if r < 1e-15:
            return self.radius, 1.0, 0.0  # every direction is as near: pick +x's opposite
        return self.radius - r, -dx / r, -dy / r

    def marker(self, near: Vec) -> MarkerGeometry:
        """A slab behind the boundary where it is nearest ``near`` (a hole has no solid fill)."""
        s, gx, gy = self.sdf(*near)
        bx, by = near[0] - s * gx, near[1] - s * gy
        h = 0.5 * self.DRAW_DEPTH
        return MarkerGeometry('cube', (bx - h * gx, by - h * gy),
                              (self.DRAW_DEPTH, min(self.radius, 0.05)), math.atan2(gy, gx))


class Scene:
    """
    A set of objects; queries return the nearest one, or a smooth blend of them near a corner.

    ``blend_radius`` k (m, :data:`BLEND_RADIUS_RANGE`, default 0: off, the nearest object wins)
    blends the objects' signed distances with the quadratic smooth minimum, folded over the
    objects in scene order (``f = s_1``, then ``f = smin_k(f, s_i)``)::

        w = clamp(1/2 + (b - a) / (2 k), 0, 1)
        smin_k(a, b) = w a + (1 - w) b - k w (1 - w)
        grad smin_k  = w grad a + (1 - w) grad b

    Where two objects' distances differ by k or more it is exactly the smaller (w is 0 or 1),
    so the distance and normal are each object's own away from a corner; within the blend zone
    (|a - b| < k, a band about the corner's bisector) the distance is lowered by at most k / 4
    (on the bisector), which rounds a concave corner: of two walls at a right angle, the
    blended surface leaves each wall k from the corner and cuts the corner by k / 4 on each
    axis (sqrt(2) k / 4 along the bisector); an avatar of radius R there stops with its centre
    at (R + k / 4) from each wall instead of R. The normal ``-grad / |grad|`` turns
    continuously from one object's normal to the other's. Where the blended gradient vanishes
    (opposite normals: a slot narrower than k) the normal is
    undefined and the nearest object's exact contact is used (the safe, unblended behaviour).
    """

    def __init__(self, objects: list[Shape], blend_radius: float = 0.0) -> None:
        """
        Create a scene; object ids must be unique.

        :param blend_radius: m, k of the smooth minimum (0: nearest object wins).
        :raises ConfigError: duplicate ids, or a blend radius out of :data:`BLEND_RADIUS_RANGE`.
        """
        ids = [o.id for o in objects]
        if len(set(ids)) != len(ids):
            raise ConfigError(f'scene: object ids must be unique, got {ids}')
        lo, hi = BLEND_RADIUS_RANGE
        if isinstance(blend_radius, bool) or not isinstance(blend_radius, (int, float)) or \
                not lo <= blend_radius <= hi:
            raise ConfigError(f'scene.blend_radius: expected a number of m in [{lo:g}, {hi:g}], '
                              f'got {blend_radius!r}')
        self.objects = list(objects)
        self.blend_radius = float(blend_radius)

    def contact(self, x: float, y: float, radius: float) -> Contact:
        """Nearest object (or the blend, see the class) to an avatar of ``radius`` at (x, y)."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return NO_CONTACT
        best = None
        k = self.blend_radius
        f = fx = fy = 0.0
        blended = False
        for i, obj in enumerate(self.objects):
            s, gx, gy = obj.sdf(x, y)
            if best is None or s < best[0]:
                best = (s, gx, gy, obj.id)
            if k > 0.0:
                if i == 0:
                    f, fx, fy = s, gx, gy
                else:
                    w = min(1.0, max(0.0, 0.5 + 0.5 * (s - f) / k))  # weight of f
                    blended = blended or 0.0 < w < 1.0
                    f, fx, fy = (w * f + (1.0 - w) * s - k * w * (1.0 - w),
                                 w * fx + (1.0 - w) * gx, w * fy + (1.0 - w) * gy)
        if best is None:
            return NO_CONTACT
        if blended:
            g = math.hypot(fx, fy)
            if g > BLEND_MIN_GRADIENT and math.isfinite(f):
                gx, gy = fx / g, fy / g
                return Contact(f - radius, f, -gx, -gy, x - f * gx, y - f * gy, best[3])
        s, gx, gy, oid = best
        return Contact(s - radius, s, -gx, -gy, x - s * gx, y - s * gy, oid)

    def near(self, points: list[Vec] | tuple[Vec, ...], reach: float) -> Scene:
        """
        The local model: the objects whose surface is within ``reach`` of one of ``points``.

        Exact where it matters: an object left out is more than ``reach`` from each point (its
        signed distance is 1-Lipschitz), and with the corner blend on, ``reach`` is widened by
        the blend radius, beyond which an object no longer enters the blend.

        :param points: m, e.g. the finger's and the ring's centres.
        :param reach: m.
        :return: a scene of those objects, in scene order, with the same blend radius.
        """
        lim = reach + self.blend_radius
        pts = [p for p in points if math.isfinite(p[0]) and math.isfinite(p[1])]
        keep = [o for o in self.objects if any(o.sdf(x, y)[0] <= lim for x, y in pts)]
        return Scene(keep, self.blend_radius)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (as in scene files); ``blend_radius`` only when blending is on."""
        out: dict[str, Any] = {'objects': [o.to_dict() for o in self.objects]}
        if self.blend_radius > 0.0:
            out['blend_radius'] = self.blend_radius
        return out


def scene_from_dict(data: Any) -> Scene:
    """
    Build a scene from plain data: ``{objects: [{id, type, ...}, ...]}``.

    Types: every registered shape (:func:`shape_types`); built in: ``half_plane`` (point,
    normal: outward, towards free space), ``disc`` (center, radius), ``box`` (min, max),
    ``hole`` (center, radius: a circular cavity, the object outside it). Optional
    ``blend_radius`` (m, default 0: off): the smooth blend of :class:`Scene`.
    Units: m.

    :raises ConfigError: naming the offending entry.
    """
    if not isinstance(data, dict) or not isinstance(data.get('objects'), list):
        raise ConfigError('scene: expected a mapping with a list "objects"')
    unknown = set(data) - {'objects', 'blend_radius'}
    if unknown:
        raise ConfigError(f"scene: unknown key(s) {', '.join(sorted(map(str, unknown)))} "
                          '(known: objects, blend_radius)')
    blend = data.get('blend_radius', 0.0)
    if blend is None:
        blend = 0.0
    if isinstance(blend, bool) or not isinstance(blend, (int, float)) or \
            not math.isfinite(blend):
        raise ConfigError(f'scene.blend_radius: expected a number of m, got {blend!r}')
    if len(data['objects']) > MAX_SCENE_OBJECTS:
        raise ConfigError(f"scene: {len(data['objects'])} objects, at most "
                          f'{MAX_SCENE_OBJECTS} (each costs distance computations every tick)')
    objs: list[Shape] = []
    for i, o in enumerate(data['objects']):
        where = f'scene.objects[{i}]'
        if not isinstance(o, dict):
            raise ConfigError(f'{where}: expected a mapping')
        oid = o.get('id', f'object{i}')
        if isinstance(oid, bool) or not isinstance(oid, (str, int)) or \
                not 0 < len(str(oid)) <= MAX_ID_LENGTH:
            raise ConfigError(f'{where}.id: expected a name of 1 to {MAX_ID_LENGTH} characters, '
                              f'got {type(oid).__name__} {str(oid)[:40]!r}')
        oid = str(oid)
        kind = o.get('type')
        cls = _SHAPES.get(kind) if isinstance(kind, str) else None
        if cls is None:
            names = shape_types()
            known = ' or '.join([', '.join(names[:-1]), names[-1]] if len(names) > 1 else names)
            raise ConfigError(f"{where}.type: unknown type '{kind}' ({known})")
        objs.append(cls.from_dict(oid, o, where))
    return Scene(objs, float(blend))


def read_bounded(path: str | Path, limit: int = MAX_SCENE_BYTES) -> str:
    """
    The text of a regular file of at most ``limit`` bytes, read without ever blocking.

    Opened non-blocking and checked before reading: a FIFO (whose open or read waits for a
    writer), a device or a directory is refused, and so is a file over the limit.

    :raises ConfigError: naming the file and why.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as exc:
        raise ConfigError(f'scene file {path}: {exc.strerror}') from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ConfigError(f'scene file {path}: not a regular file (a FIFO, device or '
                              'directory could block the node)')
        if st.st_size > limit:
            raise ConfigError(f'scene file {path}: {st.st_size} bytes, at most {limit}')
        data = os.read(fd, limit + 1)
    except OSError as exc:
        raise ConfigError(f'scene file {path}: {exc.strerror}') from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise ConfigError(f'scene file {path}: over {limit} bytes')
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError:
        raise ConfigError(f'scene file {path}: not UTF-8 text') from None


def load_scene(path: str | Path) -> Scene:
    """
    Read a scene YAML file (``objects: [...]``), or the ``scene`` section of a scenario.

    At most :data:`MAX_SCENE_BYTES` bytes and :data:`MAX_SCENE_OBJECTS` objects; the file is
    read without blocking (:func:`read_bounded`), so a bad path cannot stall a node.
    """
    text = read_bounded(path)
    data = safe_yaml(text, f'scene file {path}', MAX_SCENE_BYTES, MAX_SCENE_VALUES)
    if isinstance(data, dict) and 'objects' not in data and 'scene' in data:
        data = data['scene']
    return scene_from_dict(data)


def ramp_contact(c: Contact, radius: float, scale: float) -> Contact:
    """
    ``c`` with its penetration scaled by ``scale`` (0..1): the force of a new scene ramped in.

    An avatar of ``radius`` that the new scene puts inside an object would get the object's
    whole force on the first tick; while a scene change ramps in, its centre distance is
    raised so that it penetrates ``scale`` times as deep (d = scale * d for d < 0). Free-space
    distances, normals and closest points are unchanged.
    """
    if not (c.d < 0.0) or scale >= 1.0:
        return c
    d = max(scale, 0.0) * c.d
    return c._replace(d=d, d_center=d + radius)
