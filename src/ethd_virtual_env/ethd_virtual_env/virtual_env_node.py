"""
The /ethd_virtual_env node: distances and normals of the finger's and the ring's avatars.

Subscribes ``/ethd/finger`` (estimated finger centre), ``/joint_states`` (ring centre by forward
kinematics) and ``/ethd/controller_state`` (forces, for the markers only). Publishes
``/ethd/contact`` once per finger estimate, stamped like it, and ``/ethd/markers`` at
``marker_rate`` Hz (of wall time; in lockstep of sim time). The scene comes from
``scene_file`` (a scene YAML, or a scenario YAML's ``scene`` section); setting ``scene_file``
at run time loads the new file, and a file that does not load is refused with the reason,
keeping the old scene.
"""

from __future__ import annotations

import math
from pathlib import Path
import time

from rclpy.node import Node
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

from ethd_device.device import RING_RADIUS, DeviceParams
from ethd_device.five_bar import ring_position
from ethd_device.paths import package_data
from ethd_msgs.msg import ContactState, ControllerState, FingerState
from ethd_ros.node_main import run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.qos import marker_qos, stream_qos
from ethd_ros.ready import ReadyAnnouncer
from ethd_ros.stamps import from_ns, point, to_ns, vec
from ethd_ros.tick_gate import TickGate
from ethd_virtual_env.markers import state_markers
from ethd_virtual_env.scene import Scene, load_scene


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
    Param('marker_rate', 30.0, 'Hz, RViz marker rate (0: no markers)', lo=0.0, hi=1000.0,
          read_only=True),
    Param('timing', 'realtime', 'realtime: one contact per finger estimate; lockstep: one per '
          'sim step', choices=('realtime', 'lockstep'), read_only=True),
    Param('lockstep_timeout', 0.5, 's of wall time a lockstep tick waits for the finger '
          'estimate', lo=0.001, hi=60.0, read_only=True),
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
        self.geometry = DeviceParams().geometry
        self.lockstep = p['timing'] == 'lockstep'
        qos = stream_qos(self.lockstep)
        self.pub = self.create_publisher(ContactState, '/ethd/contact', qos)
        self.create_subscription(FingerState, '/ethd/finger', self._on_finger, qos)
        self.create_subscription(JointState, '/joint_states', self._on_joints, qos)
        self.seq = 0
        self._ring = (math.nan, math.nan)
        self._finger = (math.nan, math.nan)
        self._ring_drawn = (math.nan, math.nan)
        self._forces = ((math.nan, math.nan), (math.nan, math.nan))
        self._stamp = 0
        self._last: ContactState | None = None
        if self.lockstep:
            self.gate = TickGate(p['lockstep_timeout'])
            self.create_timer(0.05, self._release)
        if p['marker_rate'] > 0:
            self.pub_markers = self.create_publisher(MarkerArray, '/ethd/markers', marker_qos())
            self.create_subscription(ControllerState, '/ethd/controller_state', self._on_state,
                                     stream_qos(self.lockstep))
            if not self.lockstep:  # lockstep: every 1/marker_rate s of sim time, in _publish
                self.create_timer(1.0 / p['marker_rate'], self._markers)
        self._next_marker = 0
        self.announcer = ReadyAnnouncer(self, lambda: list(self.subscriptions))
        self.get_logger().info(f'scene: {len(self.scene.objects)} object(s) '
                               f"({', '.join(o.id for o in self.scene.objects)})")

    # --- parameters ---------------------------------------------------------------------------
    def _check(self, values: dict) -> None:
        path = values['scene_file']
        if path not in self._scene_cache:
            self._scene_cache = {path: _load(path)}  # raises ConfigError with the reason

    def _apply(self, values: dict, changed: set[str]) -> None:
        if 'scene_file' in changed:
            self.scene = self._scene_cache.pop(values['scene_file'], None) or \
                _load(values['scene_file'])
            self.get_logger().info(f'scene changed: {len(self.scene.objects)} object(s)')

    # --- inputs -------------------------------------------------------------------------------
    def _on_joints(self, msg: JointState) -> None:
        ring = ring_position(self.geometry, msg.position)
        if not self.lockstep:
            self._ring = ring
            return
        stamp = to_ns(msg.header.stamp)
        state = self.gate.open(stamp, {'finger'}, time.monotonic())
        if state == 'duplicate':
            if self._last is not None and to_ns(self._last.header.stamp) == stamp:
                self.pub.publish(self._last)
            return
        self.gate.put('ring', stamp, ring)
        self._release()

    def _on_finger(self, msg: FingerState) -> None:
        f = (msg.position_base.x, msg.position_base.y)
        if not self.lockstep:
            self._publish(to_ns(msg.header.stamp), f, self._ring)
            return
        self.gate.put('finger', to_ns(msg.header.stamp), f)
        self._release()

    def _on_state(self, msg: ControllerState) -> None:
        self._forces = ((msg.tracking_force.x, msg.tracking_force.y),
                        (msg.env_force.x, msg.env_force.y))

    def _release(self) -> None:
        for tick in self.gate.pop(time.monotonic()):
            self._publish(tick.stamp, tick.inputs.get('finger', (math.nan, math.nan)),
                          tick.inputs.get('ring', (math.nan, math.nan)))

    # --- outputs ------------------------------------------------------------------------------
    def _publish(self, stamp: int, finger: tuple[float, float],
                 ring: tuple[float, float]) -> None:
        p = self.params
        cf = self.scene.contact(finger[0], finger[1], p['finger_radius'])
        cr = self.scene.contact(ring[0], ring[1], p['ring_radius'])
        msg = ContactState(seq=self.seq, d_finger=cf.d, d_ring=cr.d, d_finger_center=cf.d_center,
                           d_ring_center=cr.d_center, normal=vec(cf.nx, cf.ny),
                           normal_ring=vec(cr.nx, cr.ny), closest_point=point(cf.cx, cf.cy),
                           closest_point_ring=point(cr.cx, cr.cy), object_id=cf.object_id,
                           object_id_ring=cr.object_id, finger_radius=float(p['finger_radius']),
                           ring_radius=float(p['ring_radius']))
        msg.header.stamp = from_ns(stamp)
        msg.header.frame_id = 'base'
        self.pub.publish(msg)
        self._last = msg
        self._finger, self._ring_drawn, self._stamp = finger, ring, stamp
        self.seq += 1
        if self.lockstep and p['marker_rate'] > 0 and stamp >= self._next_marker:
            self._markers()
            self._next_marker = stamp + int(1e9 / p['marker_rate'])

    def _markers(self) -> None:
        self.pub_markers.publish(state_markers(
            self.scene, from_ns(self._stamp), self._ring_drawn, self.params['ring_radius'],
            self._finger, self.params['finger_radius'], *self._forces))


def main(args: list[str] | None = None) -> None:
    """Run the virtual environment node."""
    run_node(VirtualEnvNode, args)
