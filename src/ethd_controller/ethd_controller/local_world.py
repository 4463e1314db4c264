"""
The controller's local world: the last finger state and scene model, evaluated at each tick.

The 1 kHz loop does not wait for the estimator or the virtual environment: it keeps the last
Kalman state of ``ethd/finger`` (300 Hz) and the last local scene model of ``ethd/contact``
and, at each tick, extrapolates the finger to the tick
(:func:`ethd_estimator.estimator.finger_at`) and computes the finger's and the ring's
distances and normals from the model (:meth:`ethd_virtual_env.local_model.LocalModel.contacts`).
Which state and which model step k uses is :mod:`ethd_device.step_inputs`. The headless runner
and the controller node both call :meth:`LocalWorld.at` and :func:`control_inputs`. Pure: no
rclpy.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from ethd_controller.controller import ControlInputs
from ethd_estimator.estimator import FingerEstimate, FingerSnapshot, finger_at
from ethd_virtual_env.local_model import LocalModel
from ethd_virtual_env.scene import NO_CONTACT, Contact

Vec = tuple[float, float]


class WorldAt(NamedTuple):
    """The world at one tick: the extrapolated finger and the two avatars' contacts."""

    finger: FingerEstimate
    contact: Contact        # the finger's (model's finger radius)
    contact_ring: Contact   # the ring's (model's ring radius)


class LocalWorld:
    """The last finger snapshot and scene model (replace them as they come)."""

    def __init__(self) -> None:
        """Start with neither."""
        self.finger: FingerSnapshot | None = None
        self.model: LocalModel | None = None

    def ages(self) -> dict[str, float]:
        """
        The input ages of a loop with no transport (headless, re-run): 0, inf for none yet.

        :return: ``finger_age`` and ``contact_age`` for :func:`control_inputs`.
        """
        return {'finger_age': 0.0 if self.finger is not None else math.inf,
                'contact_age': 0.0 if self.model is not None else math.inf}

    def at(self, t: float, ring: Vec, ring_vel: Vec = (math.nan, math.nan)) -> WorldAt:
        """
        The world at control time ``t`` (s).

        :param ring: X_r/0 at ``t`` (encoders), m.
        :param ring_vel: V_r at ``t`` (J q-dot), m/s: the finger's in the estimator's frame
            'ring'.
        """
        fe = finger_at(self.finger, t, ring, ring_vel)
        if self.model is None:
            return WorldAt(fe, NO_CONTACT, NO_CONTACT)
        cf, cr = self.model.contacts(t, (fe.x, fe.y), ring)
        return WorldAt(fe, cf, cr)


def control_inputs(q: Vec, dq: Vec, w: WorldAt, joint_age: float = 0.0,
                   finger_age: float = 0.0, contact_age: float = 0.0,
                   measurement_age: float | None = None, stamp: float = math.nan,
                   applied: Vec = (math.nan, math.nan)) -> ControlInputs:
    """
    The controller core's inputs for one tick.

    :param measurement_age: s (default: the estimate's own age; inf when not valid).
    :param stamp: s, the joint state's sample time.
    :param applied: N.m, the torque the drive reports it applied over the last step (the
        joint state's effort).
    """
    fe, cf, cr = w
    m_age = (fe.age if fe.valid else math.inf) if measurement_age is None else measurement_age
    return ControlInputs(
        q, dq, (fe.x, fe.y), (fe.vx, fe.vy), cf.d_center, (cf.nx, cf.ny), cr.d_center,
        (cr.nx, cr.ny), joint_age, finger_age, contact_age, m_age, (fe.ring_x, fe.ring_y),
        finger_radius=fe.radius, finger_sensors=fe.used, finger_residual=fe.residual,
        stamp=stamp, applied=applied)


def world_fields(w: WorldAt, ring_radius: float) -> dict[str, Any]:
    """What the controller publishes of the world at a tick (ControllerState's fields)."""
    fe, cf, cr = w
    return {'d_finger_center': cf.d_center, 'd_ring_center': cr.d_center,
            'normal': (cf.nx, cf.ny), 'normal_ring': (cr.nx, cr.ny),
            'closest_point': (cf.cx, cf.cy), 'closest_point_ring': (cr.cx, cr.cy),
            'object_id': cf.object_id, 'object_id_ring': cr.object_id,
            'finger_velocity': (fe.vx, fe.vy),
            'measurement_age': fe.age if fe.valid else math.inf, 'ring_radius': ring_radius}
