"""
A 2-D scene of virtual objects and the distances of circular avatars to it.

Conventions (DESIGN.md section 3): for an avatar of radius R centred at p, ``d`` is the signed
distance from its periphery to the nearest object (> 0 in free space, < 0 penetrating), ``n``
is the unit vector from the avatar's centre towards the object's closest point (into the
object), and ``closest`` is that point. Each object has a signed distance function s(p) and
outward gradient g(p); then d = s(p) - R, n = -g, closest = p - s(p) g. The nearest object wins.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import yaml

from ethd_device.errors import ConfigError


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


class SceneObject(Protocol):
    """A virtual object: an id and a signed distance function with its outward gradient."""

    id: str

    def sdf(self, x: float, y: float) -> tuple[float, float, float]:
        """(signed distance, gx, gy) of point (x, y); g is the outward unit gradient."""
        ...


def _unit(x: float, y: float, name: str) -> tuple[float, float]:
    n = math.hypot(x, y)
    if not (n > 0 and math.isfinite(n)):
        raise ConfigError(f'{name}: vector must be finite and non-zero')
    return x / n, y / n


@dataclass(frozen=True)
class HalfPlane:
    """Everything behind a line: the object is {p : (p - point) . normal <= 0}."""

    id: str
    point: tuple[float, float]
    normal: tuple[float, float]  # outward (towards free space), unit

    def sdf(self, x: float, y: float) -> tuple[float, float, float]:
        """Signed distance and outward normal."""
        nx, ny = self.normal
        return (x - self.point[0]) * nx + (y - self.point[1]) * ny, nx, ny


@dataclass(frozen=True)
class Disc:
    """A solid disc."""

    id: str
    center: tuple[float, float]
    radius: float

    def sdf(self, x: float, y: float) -> tuple[float, float, float]:
        """Signed distance and outward normal."""
        dx, dy = x - self.center[0], y - self.center[1]
        r = math.hypot(dx, dy)
        if r < 1e-15:
            return -self.radius, 1.0, 0.0
        return r - self.radius, dx / r, dy / r


@dataclass(frozen=True)
class Box:
    """A solid axis-aligned box."""

    id: str
    min: tuple[float, float]
    max: tuple[float, float]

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


class Scene:
    """A set of objects; queries return the nearest one."""

    def __init__(self, objects: list[SceneObject]) -> None:
        """Create a scene; object ids must be unique."""
        ids = [o.id for o in objects]
        if len(set(ids)) != len(ids):
            raise ConfigError(f'scene: object ids must be unique, got {ids}')
        self.objects = list(objects)

    def contact(self, x: float, y: float, radius: float) -> Contact:
        """Nearest object to an avatar of ``radius`` centred at (x, y)."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return NO_CONTACT
        best = None
        for obj in self.objects:
            s, gx, gy = obj.sdf(x, y)
            if best is None or s < best[0]:
                best = (s, gx, gy, obj.id)
        if best is None:
            return NO_CONTACT
        s, gx, gy, oid = best
        return Contact(s - radius, s, -gx, -gy, x - s * gx, y - s * gy, oid)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (as in scene files)."""
        out = []
        for o in self.objects:
            if isinstance(o, HalfPlane):
                out.append({'id': o.id, 'type': 'half_plane', 'point': list(o.point),
                            'normal': list(o.normal)})
            elif isinstance(o, Disc):
                out.append({'id': o.id, 'type': 'disc', 'center': list(o.center),
                            'radius': o.radius})
            elif isinstance(o, Box):
                out.append({'id': o.id, 'type': 'box', 'min': list(o.min), 'max': list(o.max)})
        return {'objects': out}


def _vec(obj: dict, key: str, where: str) -> tuple[float, float]:
    try:
        v = obj[key]
        x, y = float(v[0]), float(v[1])
    except (KeyError, TypeError, ValueError, IndexError):
        raise ConfigError(f'{where}.{key}: expected a list of two numbers') from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ConfigError(f'{where}.{key}: must be finite')
    return x, y


def scene_from_dict(data: Any) -> Scene:
    """
    Build a scene from plain data: ``{objects: [{id, type, ...}, ...]}``.

    Types: ``half_plane`` (point, normal: outward, towards free space), ``disc`` (center,
    radius), ``box`` (min, max). Units: m.

    :raises ConfigError: naming the offending entry.
    """
    if not isinstance(data, dict) or not isinstance(data.get('objects'), list):
        raise ConfigError('scene: expected a mapping with a list "objects"')
    objs: list[SceneObject] = []
    for i, o in enumerate(data['objects']):
        where = f'scene.objects[{i}]'
        if not isinstance(o, dict):
            raise ConfigError(f'{where}: expected a mapping')
        oid = str(o.get('id', f'object{i}'))
        kind = o.get('type')
        if kind == 'half_plane':
            objs.append(HalfPlane(oid, _vec(o, 'point', where),
                                  _unit(*_vec(o, 'normal', where), f'{where}.normal')))
        elif kind == 'disc':
            r = o.get('radius')
            if not isinstance(r, (int, float)) or not r > 0 or not math.isfinite(r):
                raise ConfigError(f'{where}.radius: expected a number > 0')
            objs.append(Disc(oid, _vec(o, 'center', where), float(r)))
        elif kind == 'box':
            lo, hi = _vec(o, 'min', where), _vec(o, 'max', where)
            if not (hi[0] > lo[0] and hi[1] > lo[1]):
                raise ConfigError(f'{where}: max must exceed min on both axes')
            objs.append(Box(oid, lo, hi))
        else:
            raise ConfigError(f"{where}.type: unknown type '{kind}' "
                              '(half_plane, disc or box)')
    return Scene(objs)


def load_scene(path: str | Path) -> Scene:
    """Read a scene YAML file (``objects: [...]``), or the ``scene`` section of a scenario."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise ConfigError(f'scene file {path}: {exc.strerror}') from None
    except yaml.YAMLError as exc:
        raise ConfigError(f'scene file {path}: not valid YAML ({exc})') from None
    if isinstance(data, dict) and 'objects' not in data and 'scene' in data:
        data = data['scene']
    return scene_from_dict(data)
