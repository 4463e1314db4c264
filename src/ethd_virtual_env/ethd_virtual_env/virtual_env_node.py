"""
The /ethd_virtual_env node: the scene near the finger, for the controller's 1 kHz loop.

Subscribes ``ethd/finger`` (the estimator's Kalman state, once per scan, with the ring pose at
the scan) and ``ethd/controller_state`` (forces, for the markers only: polled, taken when a
marker is due, :class:`~ethd_ros.polled.PolledSubscription`). Publishes
``ethd/contact`` once per finger state, stamped like it, and at once on a scene change: the
distances and normals of the finger's and the ring's avatars there, and the **local model**
the controller evaluates at each tick (:mod:`ethd_virtual_env.local_model`): the scene's
objects within ``reach`` of the finger and the ring, each exactly as the scene holds it, and
the ramp of a scene change. Also ``ethd/markers`` every 1/``marker_rate`` s of the stamps
(relative names: ``/ethd/...`` in the root namespace). The scene comes from ``scene_file``
(a scene YAML, or a scenario YAML's ``scene`` section); setting ``scene_file`` at run time
loads the new file, and a file that does not load is refused with the reason, keeping the old
scene. A scene file is read without blocking and bounded (a regular file of at most 64 KiB,
at most 64 objects: a FIFO or a huge file is refused, never waited on), and a new scene's
force ramps in over ``scene_ramp`` s of the stamps: an avatar the new scene puts inside an
object penetrates by a growing fraction of its depth, so no force jumps.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile
from visualization_msgs.msg import MarkerArray

from ethd_device.device import RING_RADIUS
from ethd_device.paths import package_data
from ethd_msgs.msg import ContactState, ControllerState, FingerState
from ethd_ros.node_main import SENSING_PRIORITY, run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.polled import PolledSubscription, cdr_stamp
from ethd_ros.qos import marker_qos, stream_qos
from ethd_ros.ready import ReadyAnnouncer
from ethd_ros.stamps import from_ns, to_ns
from ethd_ros.ticks import timing_params
from ethd_ros.wire import M, WirePublisher, header, point, subscribe, vec
from ethd_virtual_env.local_model import DEFAULT_REACH, REACH_RANGE, LocalModel, build_model
from ethd_virtual_env.markers import state_markers
from ethd_virtual_env.scene import Scene, load_scene, ramp_contact

#: controller states kept for the taking between two finger states (3-4 at 1 kHz and 300 Hz)
STATE_HISTORY = 20


def default_scene_file() -> str:
    """The bundled scene of the paper's experiments: a wall at x = 15 mm."""
    return str(package_data('ethd_virtual_env', 'config',
                            Path(__file__).resolve().parent.parent / 'config') /
               'paper_wall.yaml')


PARAMS = [
    Param('scene_file', '', 'Path of the scene YAML (objects: [...]) or of a scenario YAML '
          "whose 'scene' section is used; empty: the bundled paper wall. Settable at run time"),
    Param('finger_radius', 0.0075, "m, radius of the finger's avatar for d_finger", lo=0.0,
          hi=0.1),
    Param('ring_radius', RING_RADIUS, "m, radius of the ring's avatar (R_r) for d_ring",
          lo=0.001, hi=0.1, read_only=True),
    Param('scene_ramp', 0.2, "s, a new scene's penetrations ramp in over this (0: at once)",
          lo=0.0, hi=10.0),
    Param('reach', DEFAULT_REACH, "m, the local model holds the objects within this of the "
          "finger's or the ring's centre (the laws' range, 23 mm with the paper's radii, plus "
          'the travel until the next model)', lo=REACH_RANGE[0], hi=REACH_RANGE[1]),
    Param('marker_rate', 30.0, 'Hz, RViz marker rate (0: no markers)', lo=0.0, hi=1000.0,
          read_only=True),
    *[s for s in timing_params() if s.name == 'timing'],
]


def _load(path: str) -> Scene:
    return load_scene(path or default_scene_file())


class VirtualEnvNode(Node):
    """Thin adapter around :class:`ethd_virtual_env.scene.Scene`."""

    def __init__(self) -> None:
        """Declare parameters, load the scene, subscribe."""
        super().__init__('ethd_virtual_env')
        self._scene_cache: dict[str, Scene] = {}
        self.params = p = NodeParams(self, PARAMS, validate=self._check, apply=self._apply)
        self.scene = self._scene_cache.pop(p['scene_file'], None) or _load(p['scene_file'])
        self.lockstep = p['timing'] == 'lockstep'
        self.loop_priority = 0 if self.lockstep else SENSING_PRIORITY
        qos = stream_qos(self.lockstep)
        self.pub = WirePublisher(self, ContactState, 'ethd/contact', self.lockstep)
        subscribe(self, FingerState, 'ethd/finger', self._on_finger, qos)
        self.seq = 0
        self.version = 0
        self._last: tuple[int, tuple[float, float], tuple[float, float]] | None = None
        self._marker_due: tuple[int, tuple[float, float], tuple[float, float]] | None = None
        self.states: PolledSubscription | None = None
        if p['marker_rate'] > 0:
            self.pub_markers = self.create_publisher(MarkerArray, 'ethd/markers', marker_qos())
            depth = QoSProfile(depth=STATE_HISTORY, reliability=qos.reliability,
                               durability=qos.durability)
            self.states = PolledSubscription(self, ControllerState, 'ethd/controller_state',
                                             depth)
        self._next_marker = 0
        self._ramp_start: int | None = None  # ns stamp the running scene change started at
        self._ramp_pending = False
        self.announcer = ReadyAnnouncer(
            self, lambda: [*self.subscriptions, *([self.states] if self.states else [])])
        blend = self.scene.blend_radius
        self.get_logger().info(f'scene: {len(self.scene.objects)} object(s) '
                               f"({', '.join(o.id for o in self.scene.objects)})"
                               + (f', corners blended over {blend:g} m' if blend > 0 else ''))

    # --- parameters ---------------------------------------------------------------------------
    def _check(self, values: dict) -> None:
        path = values['scene_file']
        if path not in self._scene_cache:
            self._scene_cache = {path: _load(path)}  # raises ConfigError with the reason

    def _apply(self, values: dict, changed: set[str]) -> None:
        if 'scene_file' in changed:
            self.scene = self._scene_cache.pop(values['scene_file'], None) or \
                _load(values['scene_file'])
            self._ramp_pending = self.params['scene_ramp'] > 0.0
            self.version += 1
            self.get_logger().info(f'scene changed: {len(self.scene.objects)} object(s), force '
                                   f"ramped in over {self.params['scene_ramp']} s")
            if self._last is not None:  # the controller gets the new model at once
                self._publish(*self._last)

    # --- inputs -------------------------------------------------------------------------------
    def close(self) -> None:
        """Release the polled subscription."""
        if self.states is not None:
            self.states.destroy()

    def _draw_due_marker(self) -> None:
        """Draw the due markers with their step's forces, once that step's state has come."""
        due = self._marker_due
        if due is None or self.states is None:
            return
        stamp, ring, finger = due
        for data in self.states.take():
            s = cdr_stamp(data)
            if s is None or s < stamp:
                continue
            try:
                msg = self.states.decode(data)
            except Exception:  # noqa: BLE001 - rosbags raises several types for bad CDR
                continue
            self._marker_due = None
            p = self.params
            self.pub_markers.publish(state_markers(
                self.scene, from_ns(stamp), ring, p['ring_radius'], finger, p['finger_radius'],
                (msg.tracking_force.x, msg.tracking_force.y),
                (msg.env_force.x, msg.env_force.y)))
            return

    def _on_finger(self, fs: Any) -> None:
        stamp = to_ns(fs.header.stamp)
        if self._last is not None and stamp <= self._last[0]:
            return  # a re-sent state: its contact went out already
        finger = (fs.position_base.x, fs.position_base.y) if fs.valid else \
            (math.nan, math.nan)
        ring = (fs.ring_position.x, fs.ring_position.y)
        self._last = (stamp, finger, ring)
        if self._marker_due is not None:
            self._draw_due_marker()   # the last one's: its step's state has come by now
        self._publish(stamp, finger, ring)

    # --- outputs ------------------------------------------------------------------------------
    def _ramp(self, stamp: int) -> tuple[float, float]:
        """(scale at ``stamp``, growth 1/s) of the running scene-change ramp, (1, 0) if none."""
        p = self.params
        if self._ramp_pending:
            self._ramp_start, self._ramp_pending = stamp, False
        if self._ramp_start is None or not p['scene_ramp']:
            self._ramp_start = None
            return 1.0, 0.0
        k = (stamp - self._ramp_start) / (p['scene_ramp'] * 1e9)
        if k >= 1.0:
            self._ramp_start = None
            return 1.0, 0.0
        return max(k, 0.0), 1.0 / p['scene_ramp']

    def _publish(self, stamp: int, finger: tuple[float, float],
                 ring: tuple[float, float]) -> None:
        p = self.params
        cf = self.scene.contact(finger[0], finger[1], p['finger_radius'])
        cr = self.scene.contact(ring[0], ring[1], p['ring_radius'])
        scale, rate = self._ramp(stamp)
        if scale < 1.0:
            cf = ramp_contact(cf, p['finger_radius'], scale)
            cr = ramp_contact(cr, p['ring_radius'], scale)
        model: LocalModel = build_model(self.scene, stamp * 1e-9, finger, ring, p['reach'],
                                        self.version, (scale, rate), p['finger_radius'],
                                        p['ring_radius'])
        msg = M.ContactState(
            header=header(stamp, 'base'), seq=self.seq, d_finger=float(cf.d),
            d_ring=float(cr.d), d_finger_center=float(cf.d_center),
            d_ring_center=float(cr.d_center), normal=vec(cf.nx, cf.ny),
            normal_ring=vec(cr.nx, cr.ny), closest_point=point(cf.cx, cf.cy),
            closest_point_ring=point(cr.cx, cr.cy), object_id=cf.object_id,
            object_id_ring=cr.object_id, finger_radius=float(p['finger_radius']),
            ring_radius=float(p['ring_radius']),
            objects=[M.SceneObject(id=o.id, type=o.type_name,
                                   values=np.asarray(o.to_values(), dtype=float))
                     for o in model.scene.objects],
            blend_radius=float(model.scene.blend_radius), reach=float(model.reach),
            scene_version=int(self.version) & 0xFFFFFFFF, ramp_scale=float(scale),
            ramp_rate=float(rate))
        self.pub.publish(msg)
        self.seq += 1
        if p['marker_rate'] > 0 and stamp >= self._next_marker:
            self._marker_due = (stamp, ring, finger)  # drawn when its controller state comes
            self._next_marker = stamp + int(1e9 / p['marker_rate'])


def main(args: list[str] | None = None) -> None:
    """Run the virtual environment node."""
    run_node(VirtualEnvNode, args)
