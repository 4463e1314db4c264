"""
Write a run (headless log) as a rosbag2 bag with the graph's topics and message types.

Topics: /joint_states, /ethd/joint_torques, /ethd/proximity,
/ethd/finger, /ethd/contact, /ethd/controller_state, /ethd/finger_truth. The bag's metadata
carries the scenario (``custom_data['ethd.scenario']``, YAML) so analysis can name it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
import yaml

from ethd_bag.typestore import typestore

TOPICS = {
    '/joint_states': 'sensor_msgs/msg/JointState',
    '/ethd/joint_torques': 'sensor_msgs/msg/JointState',
    '/ethd/proximity': 'ethd_msgs/msg/ProximityScan',
    '/ethd/finger': 'ethd_msgs/msg/FingerState',
    '/ethd/contact': 'ethd_msgs/msg/ContactState',
    '/ethd/controller_state': 'ethd_msgs/msg/ControllerState',
    '/ethd/finger_truth': 'ethd_msgs/msg/FingerTruth',
}
JOINT_NAMES = ['joint1', 'joint2']
STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}


class RunLog(Protocol):
    """What the writer needs of a run's log (the headless runner's ``RunLog``)."""

    scenario: Any
    ticks: dict[str, np.ndarray]
    scan_t: np.ndarray
    scan_counts: np.ndarray
    angles: np.ndarray
    ring_radius: float
    modes: list[str]
    object_ids: list[tuple[str, str]]


class MsgFactory:
    """Builds rosbags message objects of the graph's types."""

    def __init__(self) -> None:
        """Look the classes up once."""
        ts = typestore()
        t = ts.types
        self.ts = ts
        self.Time = t['builtin_interfaces/msg/Time']
        self.Header = t['std_msgs/msg/Header']
        self.Point = t['geometry_msgs/msg/Point']
        self.Vector3 = t['geometry_msgs/msg/Vector3']
        self.JointState = t['sensor_msgs/msg/JointState']
        self.ProximityScan = t['ethd_msgs/msg/ProximityScan']
        self.FingerState = t['ethd_msgs/msg/FingerState']
        self.ContactState = t['ethd_msgs/msg/ContactState']
        self.ControllerState = t['ethd_msgs/msg/ControllerState']
        self.FingerTruth = t['ethd_msgs/msg/FingerTruth']

    def header(self, t: float, frame: str) -> object:
        """Header at time t (s)."""
        ns = int(round(t * 1e9))
        return self.Header(stamp=self.Time(sec=ns // 1_000_000_000,
                                           nanosec=ns % 1_000_000_000), frame_id=frame)

    def point(self, x: float, y: float) -> object:
        """A Point in the plane."""
        return self.Point(x=float(x), y=float(y), z=0.0)

    def vec(self, x: float, y: float) -> object:
        """A Vector3 in the plane."""
        return self.Vector3(x=float(x), y=float(y), z=0.0)


def write_bag(log: RunLog, path: str | Path, storage: str = 'mcap') -> Path:
    """
    Write ``log`` to a new bag directory ``path``.

    :raises FileExistsError: when ``path`` exists.
    """
    path = Path(path)
    if path.exists():
        raise FileExistsError(f'{path} exists already, not overwriting')
    mf = MsgFactory()
    ts = mf.ts
    T = log.ticks
    n = len(T['t'])
    scn = log.scenario
    with Writer(path, version=9, storage_plugin=STORAGES[storage]) as writer:
        writer.set_custom_data('ethd.scenario', yaml.safe_dump(scn.data, sort_keys=False))
        conns = {topic: writer.add_connection(topic, mtype, typestore=ts)
                 for topic, mtype in TOPICS.items()}
        scans = iter(range(len(log.scan_t)))
        next_scan = next(scans, None)
        angles = [float(a) for a in log.angles]
        rf_env = scn.controller.finger_radius
        for k in range(n):
            t = float(T['t'][k])
            stamp = int(round(t * 1e9))
            msgs = []
            while next_scan is not None and log.scan_t[next_scan] <= t + 1e-12:
                msgs.append(('/ethd/proximity', mf.ProximityScan(
                    header=mf.header(log.scan_t[next_scan], 'ring'), seq=next_scan,
                    counts=np.asarray(log.scan_counts[next_scan], dtype=np.uint16),
                    angles=np.asarray(angles), ring_radius=float(log.ring_radius))))
                next_scan = next(scans, None)
            hdr = mf.header(t, 'base')
            msgs.append(('/joint_states', mf.JointState(
                header=hdr, name=JOINT_NAMES,
                position=np.array([T['q1'][k], T['q2'][k]]),
                velocity=np.array([T['dq1'][k], T['dq2'][k]]),
                effort=np.array([T['effort1'][k], T['effort2'][k]]))))
            valid = bool(T['f_valid'][k])
            msgs.append(('/ethd/finger', mf.FingerState(
                header=hdr, seq=k, valid=valid,
                position_ring=mf.point(T['f_rx'][k], T['f_ry'][k]),
                position_base=mf.point(T['f_x'][k], T['f_y'][k]),
                velocity=mf.vec(T['f_vx'][k], T['f_vy'][k]), radius=float(T['f_radius'][k]),
                measurement_age=float(T['f_age'][k]) if valid else math.inf,
                method=0 if scn.estimator.method == 'polygon' else 1,
                sensors_used=int(T['f_used'][k]))))
            msgs.append(('/ethd/contact', mf.ContactState(
                header=hdr, seq=k, d_finger=float(T['c_d_finger'][k]),
                d_ring=float(T['c_d_ring'][k]),
                d_finger_center=float(T['c_d_fc'][k]), d_ring_center=float(T['c_d_rc'][k]),
                normal=mf.vec(T['c_nx'][k], T['c_ny'][k]),
                normal_ring=mf.vec(T['c_nrx'][k], T['c_nry'][k]),
                closest_point=mf.point(T['c_px'][k], T['c_py'][k]),
                closest_point_ring=mf.point(T['c_prx'][k], T['c_pry'][k]),
                object_id=log.object_ids[k][0], object_id_ring=log.object_ids[k][1],
                finger_radius=rf_env, ring_radius=scn.controller.ring_radius)))
            status = int(T['status'][k])
            msgs.append(('/ethd/controller_state', mf.ControllerState(
                header=hdr, seq=k, mode=log.modes[k], status=status,
                status_reason='' if status == 0 else 'input stale or invalid',
                beta=float(T['beta'][k]), switch_gain=float(T['switch_gain'][k]),
                d_finger=float(T['d_f'][k]), d_ring=float(T['d_r'][k]),
                delta_x=mf.vec(T['dx_x'][k], T['dx_y'][k]),
                tracking_force=mf.vec(T['ft_x'][k], T['ft_y'][k]),
                env_force=mf.vec(T['fe_x'][k], T['fe_y'][k]),
                ring_position=mf.point(T['ring_x'][k], T['ring_y'][k]),
                finger_position=mf.point(T['f_x'][k], T['f_y'][k]),
                torque=np.array([T['tau1'][k], T['tau2'][k]]),
                saturated=bool(T['saturated'][k]))))
            msgs.append(('/ethd/joint_torques', mf.JointState(
                header=hdr, name=JOINT_NAMES, position=np.zeros(0), velocity=np.zeros(0),
                effort=np.array([T['tau1'][k], T['tau2'][k]]))))
            msgs.append(('/ethd/finger_truth', mf.FingerTruth(
                header=hdr, seq=k, position=mf.point(T['true_x'][k], T['true_y'][k]),
                velocity=mf.vec(T['true_vx'][k], T['true_vy'][k]), radius=scn.finger.radius,
                contact_force=mf.vec(T['fc_x'][k], T['fc_y'][k]),
                position_ring=mf.point(T['true_x'][k] - T['true_ring_x'][k],
                                       T['true_y'][k] - T['true_ring_y'][k]),
                ring_position=mf.point(T['true_ring_x'][k], T['true_ring_y'][k]),
                reference=mf.point(T['ref_x'][k], T['ref_y'][k]))))
            for topic, msg in msgs:
                writer.write(conns[topic], stamp, ts.serialize_cdr(msg, TOPICS[topic]))
    return path
