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

from ethd_virtual_env.scene import NO_CONTACT, Contact, Scene, get_shape, ramp_contact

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
                    ramp_rate: float, finger_radius: float, ring_radius: float) -> LocalModel:
    """
    A model from a ContactState's fields.

    :param objects: (id, type, values) of each object.
    :raises KeyError: an unknown shape type.
    :raises ConfigError: values that do not fit the shape, or a bad blend radius.
    """
    shapes = [get_shape(kind).from_values(oid, values) for oid, kind, values in objects]
    return LocalModel(stamp, Scene(shapes, blend_radius), reach, version, ramp_scale, ramp_rate,
                      finger_radius, ring_radius)


def no_model_contacts() -> tuple[Contact, Contact]:
    """The contacts without a model: no object (NaN distances)."""
    return NO_CONTACT, NO_CONTACT


def finite_model(model: LocalModel) -> bool:
    """True when the model's numbers are usable (reach, ramp)."""
    return (math.isfinite(model.reach) and model.reach > 0 and math.isfinite(model.ramp_scale)
            and math.isfinite(model.ramp_rate))
