"""
The local model of the scene: what the virtual environment hands the 1 kHz loop.

The virtual environment publishes, per finger estimate (300 Hz) and on every scene change, the
objects within ``reach`` of the finger's and the ring's centres, each exactly as the scene holds
it (a plane as its point and normal, a disc as its centre and radius, the corner blend as the
blend radius), with the ramp of a scene change. The controller evaluates the finger's and the
ring's distances and normals from it at its own rate (:meth:`LocalModel.contacts`): a haptic
loop on a local model of the world, kept fresh by a slower process (Adachi et al. 1995's
intermediate representation; CHAI3D's haptic thread). Inside ``reach`` the model is the scene
itself, so it adds no error; an object farther than ``reach`` from both centres is left out,
which is exact for the laws as long as ``reach`` exceeds the distance at which an object
acts on them (R_r + R_f,max, 23 mm with the paper's radii, beyond which beta is 1, Delta X 0
and F_e 0) plus the way the avatars travel until the next model.

Pure: no rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from ethd_virtual_env.scene import Contact, Scene, get_shape, ramp_contact

#: m, default reach: the laws' range with the largest radii allowed (30 mm) plus 0.6 m/s (a
#: little over the paper's 0.45 m/s) for the 50 ms a finger estimate may age
DEFAULT_REACH = 0.06
#: m, inclusive range of ``reach``
REACH_RANGE = (0.005, 1.0)


@dataclass(frozen=True)
class LocalModel:
    """One local model: the objects within reach, and the ramp of a scene change."""

    stamp: float                  # s, time of the finger estimate it was made for
    scene: Scene                  # the objects within reach (scene order) and the blend
    reach: float                  # m
    version: int = 0              # scene version (+1 per scene loaded)
    ramp_scale: float = 1.0       # penetration scale at ``stamp`` (1: no ramp)
    ramp_rate: float = 0.0        # 1/s, growth of the scale after ``stamp``
    finger_radius: float = 0.0    # m, the finger avatar's radius of the ramp (d_finger)
    ring_radius: float = 0.0      # m, the ring avatar's

    def scale_at(self, t: float) -> float:
        """The ramp's penetration scale at time ``t`` (s): 1 once the ramp is over."""
        if self.ramp_scale >= 1.0:
            return 1.0
        return min(1.0, self.ramp_scale + self.ramp_rate * max(t - self.stamp, 0.0))

    def contacts(self, t: float, finger: tuple[float, float],
                 ring: tuple[float, float]) -> tuple[Contact, Contact]:
        """
        The finger's and the ring's contacts at time ``t`` (s), ramp applied.

        :param finger: m, the finger centre X_f/0 at ``t``.
        :param ring: m, the ring centre X_r/0 at ``t``.
        :return: (finger contact with ``finger_radius``, ring contact with ``ring_radius``).
        """
        cf = self.scene.contact(finger[0], finger[1], self.finger_radius)
        cr = self.scene.contact(ring[0], ring[1], self.ring_radius)
        k = self.scale_at(t)
        if k < 1.0:
            cf = ramp_contact(cf, self.finger_radius, k)
            cr = ramp_contact(cr, self.ring_radius, k)
        return cf, cr


def build_model(scene: Scene, stamp: float, finger: tuple[float, float],
                ring: tuple[float, float], reach: float = DEFAULT_REACH, version: int = 0,
                ramp: tuple[float, float] = (1.0, 0.0), finger_radius: float = 0.0,
                ring_radius: float = 0.0) -> LocalModel:
    """
    The local model of ``scene`` around the finger and the ring at ``stamp``.

    :param ramp: (scale at ``stamp``, growth rate 1/s) of a running scene-change ramp.
    """
    return LocalModel(stamp, scene.near((finger, ring), reach), reach, version,
                      float(ramp[0]), float(ramp[1]), finger_radius, ring_radius)


def model_from_wire(stamp: float, objects: list[tuple[str, str, list[float]]],
                    blend_radius: float, reach: float, version: int, ramp_scale: float,
                    ramp_rate: float, finger_radius: float, ring_radius: float,
                    last: LocalModel | None = None) -> LocalModel:
    """
    A model from a ContactState's fields.

    :param objects: (id, type, values) of each object.
    :param last: a model whose scene is reused when it holds exactly these objects.
    :raises KeyError: an unknown shape type.
    :raises ConfigError: values that do not fit the shape, or a bad blend radius.
    """
    if last is not None and last.scene.blend_radius == blend_radius and \
            _wire(last.scene) == objects:
        scene = last.scene
    else:
        shapes = [get_shape(kind).from_values(oid, values) for oid, kind, values in objects]
        scene = Scene(shapes, blend_radius)
    return LocalModel(stamp, scene, reach, version, ramp_scale, ramp_rate, finger_radius,
                      ring_radius)


def _wire(scene: Scene) -> list[tuple[str, str, list[float]]]:
    """A scene's objects as (id, type, values), as :func:`model_from_wire` takes them."""
    return [(o.id, o.type_name, o.to_values()) for o in scene.objects]


def model_error(scene: Scene, speed: float = 0.45, horizon: float = 0.02,
                law_range: float = 0.03, reach: float = DEFAULT_REACH, spacing: float = 0.004,
                directions: int = 16, steps: int = 8) -> dict[str, float]:
    """
    The error a local model adds against the whole scene, for avatars moving after the model.

    Models are made at points around every object (a grid of ``spacing`` over the objects'
    surfaces +-``law_range``); from each, the avatar travels at ``speed`` for up to
    ``horizon`` s in ``directions`` directions, and the model's centre distance and normal are
    compared with the whole scene's wherever the scene's distance is within ``law_range``
    (beyond it no law sees the object).

    :return: ``max_distance_error_m``, ``max_normal_error`` (|n_model - n_scene|), the number
        of ``comparisons`` and of ``left_out`` points (model empty where the scene is within
        range: never, for a reach above ``law_range`` + ``speed`` x ``horizon``).
    """
    pts: list[tuple[float, float]] = []
    for obj in scene.objects:
        c = obj.marker((0.0, 0.42)).center
        n = int(round(2 * (law_range + 0.03) / spacing))
        for i in range(n + 1):
            for j in range(n + 1):
                p = (c[0] - law_range - 0.03 + i * spacing, c[1] - law_range - 0.03 + j * spacing)
                if abs(obj.sdf(*p)[0]) <= law_range:
                    pts.append(p)
    worst_d = worst_n = 0.0
    count = left_out = 0
    for p0 in pts:
        model = build_model(scene, 0.0, p0, p0, reach)
        for a in range(directions):
            ux, uy = math.cos(2 * math.pi * a / directions), math.sin(2 * math.pi * a / directions)
            for s in range(1, steps + 1):
                t = horizon * s / steps
                x, y = p0[0] + speed * t * ux, p0[1] + speed * t * uy
                exact = scene.contact(x, y, 0.0)
                if not exact.d_center <= law_range:
                    continue
                got = model.scene.contact(x, y, 0.0)
                count += 1
                if not math.isfinite(got.d_center):
                    left_out += 1
                    continue
                worst_d = max(worst_d, abs(got.d_center - exact.d_center))
                worst_n = max(worst_n, math.hypot(got.nx - exact.nx, got.ny - exact.ny))
    return {'max_distance_error_m': worst_d, 'max_normal_error': worst_n,
            'comparisons': count, 'left_out': left_out}
