"""
Read a bag of the graph or of the headless runner back into per-tick columns.

The columns are those of ``ethd_sim.headless.TICK_COLUMNS`` that the bag's topics carry, each
a numpy array aligned on the /ethd/controller_state ticks; messages of the other 1 kHz
topics are matched to those ticks by header stamp.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader
import yaml

from ethd_bag.errors import BagError, bag_error
from ethd_bag.typestore import typestore

REQUIRED = ('/ethd/controller_state', '/ethd/contact', '/ethd/finger_truth')
#: Topics the analysis decodes (others, e.g. /clock or /ethd/markers, are only counted).
ANALYSED = (*REQUIRED, '/ethd/proximity', '/ethd/finger', '/joint_states')


@dataclass
class Recording:
    """A bag's contents as columns."""

    path: Path
    columns: dict[str, np.ndarray]
    scenario: dict[str, Any] | None
    counts: dict[str, int] = field(default_factory=dict)
    modes: list[str] = field(default_factory=list)
    scan_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    scan_counts: np.ndarray = field(default_factory=lambda: np.zeros((0, 16)))
    angles: np.ndarray = field(default_factory=lambda: np.zeros(0))


def _stamp(msg: Any) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def _reader(path: Path) -> AnyReader:
    if not path.exists():
        raise BagError(f'{path}: no such bag')
    try:
        reader = AnyReader([path], default_typestore=typestore())
        reader.open()
    except Exception as exc:  # rosbags raises many types for corrupt input
        raise bag_error(path, 'not a readable rosbag2 bag', exc) from None
    return reader


def bag_info(path: str | Path) -> tuple[float, dict[str, tuple[str, int]]]:
    """
    Duration (s) and topic -> (type, message count) of a bag.

    :raises BagError: unreadable bag.
    """
    reader = _reader(Path(path))
    try:
        out: dict[str, tuple[str, int]] = {}
        for c in reader.connections:
            typ, cnt = out.get(c.topic, (c.msgtype, 0))
            out[c.topic] = (typ, cnt + c.msgcount)
        return (reader.end_time - reader.start_time) * 1e-9, out
    except Exception as exc:
        raise BagError(f'{path}: {exc}') from None
    finally:
        reader.close()


def bag_scenario(path: str | Path) -> dict[str, Any] | None:
    """The scenario stored in a bag's metadata (``custom_data['ethd.scenario']``), if any."""
    try:
        info = yaml.safe_load((Path(path) / 'metadata.yaml').read_text())
        custom = info['rosbag2_bagfile_information'].get('custom_data') or {}
        scen = yaml.safe_load(custom['ethd.scenario']) if 'ethd.scenario' in custom else None
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return None
    return scen if isinstance(scen, dict) else None


def load_messages(path: str | Path, topics: list[str] | None = None
                  ) -> tuple[list[tuple[str, int, bytes]], dict[str, str]]:
    """
    Every message of a bag, serialized, in bag-time order: [(topic, ns, data)], topic -> type.

    :raises BagError: unreadable, truncated or corrupted bag; a requested topic absent.
    """
    path = Path(path)
    reader = _reader(path)
    try:
        have = {c.topic: c.msgtype for c in reader.connections}
        if topics:
            absent = [t for t in topics if t not in have]
            if absent:
                raise BagError(f'{path}: no topic(s) {", ".join(absent)} '
                               f'(has: {", ".join(sorted(have))})')
            have = {t: have[t] for t in topics}
        conns = [c for c in reader.connections if c.topic in have]
        try:
            msgs = [(c.topic, ts, bytes(raw)) for c, ts, raw in reader.messages(conns)]
        except Exception as exc:
            raise bag_error(path, 'truncated or corrupted', exc) from None
        return msgs, have
    finally:
        reader.close()


def bag_topics(path: str | Path) -> dict[str, tuple[str, int]]:
    """Topic -> (type, message count) of a bag."""
    return bag_info(path)[1]


def read_recording(path: str | Path) -> Recording:
    """
    Read the analysis columns of a bag.

    :raises BagError: unreadable, truncated or corrupted bag, or a required topic missing.
    """
    path = Path(path)
    reader = _reader(path)
    try:
        topics = {c.topic for c in reader.connections}
        missing = [t for t in REQUIRED if t not in topics]
        if missing:
            raise BagError(f'{path}: lacks topic(s) {", ".join(missing)} needed for analysis')
        scen = bag_scenario(path)
        rows: dict[str, dict[float, tuple]] = {t: {} for t in topics}
        scans_t, scans_c, angles, modes = [], [], np.zeros(0), []
        counts: dict[str, int] = {}
        try:
            for conn, _ts, raw in reader.messages():
                counts[conn.topic] = counts.get(conn.topic, 0) + 1
                if conn.topic not in ANALYSED:
                    continue
                msg = reader.deserialize(raw, conn.msgtype)
                top = conn.topic
                if top == '/ethd/proximity':
                    scans_t.append(_stamp(msg))
                    scans_c.append(np.asarray(msg.counts))
                    angles = np.asarray(msg.angles)
                    continue
                key = round(_stamp(msg), 6)
                if top == '/ethd/controller_state':
                    m = msg
                    rows[top][key] = (
                        m.status, m.beta, m.switch_gain, m.d_finger, m.d_ring, m.delta_x.x,
                        m.delta_x.y, m.tracking_force.x, m.tracking_force.y, m.env_force.x,
                        m.env_force.y, m.ring_position.x, m.ring_position.y, m.saturated,
                        m.finger_position.x, m.finger_position.y,
                        *(list(m.torque) + [np.nan, np.nan])[:2], m.mode)
                elif top == '/ethd/contact':
                    m = msg
                    rows[top][key] = (m.d_finger, m.d_ring, m.d_finger_center, m.d_ring_center,
                                      m.normal.x, m.normal.y, m.normal_ring.x, m.normal_ring.y,
                                      m.closest_point.x, m.closest_point.y,
                                      m.closest_point_ring.x, m.closest_point_ring.y)
                elif top == '/ethd/finger_truth':
                    m = msg
                    rows[top][key] = (m.position.x, m.position.y, m.velocity.x, m.velocity.y,
                                      m.contact_force.x, m.contact_force.y, m.reference.x,
                                      m.reference.y, m.radius)
                elif top == '/ethd/finger':
                    m = msg
                    rows[top][key] = (m.valid, m.position_ring.x, m.position_ring.y,
                                      m.position_base.x, m.position_base.y, m.velocity.x,
                                      m.velocity.y, m.radius, m.measurement_age,
                                      m.sensors_used)
                elif top == '/joint_states':
                    m = msg
                    rows[top][key] = (*m.position[:2], *m.velocity[:2], *m.effort[:2])
        except BagError:
            raise
        except Exception as exc:
            raise bag_error(path, 'truncated or corrupted', exc) from None
    finally:
        reader.close()
    ticks = sorted(rows['/ethd/controller_state'])
    if not ticks:
        raise BagError(f'{path}: /ethd/controller_state holds no messages')
    t0 = ticks[0]  # times relative to the first tick (real-time bags carry wall-clock stamps)
    cols: dict[str, np.ndarray] = {'t': np.array(ticks) - t0}
    layout = {
        '/ethd/controller_state': ('status', 'beta', 'switch_gain', 'd_f', 'd_r', 'dx_x',
                                   'dx_y', 'ft_x', 'ft_y', 'fe_x', 'fe_y', 'ring_x', 'ring_y',
                                   'saturated', 'f_x', 'f_y', 'tau1', 'tau2'),
        '/ethd/contact': ('c_d_finger', 'c_d_ring', 'c_d_fc', 'c_d_rc', 'c_nx', 'c_ny', 'c_nrx',
                          'c_nry', 'c_px', 'c_py', 'c_prx', 'c_pry'),
        '/ethd/finger_truth': ('true_x', 'true_y', 'true_vx', 'true_vy', 'fc_x', 'fc_y',
                               'ref_x', 'ref_y', 'true_radius'),
        '/ethd/finger': ('f_valid', 'f_rx', 'f_ry', 'f_x_est', 'f_y_est', 'f_vx', 'f_vy',
                         'f_radius', 'f_age', 'f_used'),
        '/joint_states': ('q1', 'q2', 'dq1', 'dq2', 'effort1', 'effort2'),
    }
    for topic, names in layout.items():
        if topic not in rows:
            continue
        table = rows[topic]
        nan_row = (np.nan,) * (len(names) + (1 if topic == '/ethd/controller_state' else 0))
        data = [table.get(k, nan_row) for k in ticks]
        if topic == '/ethd/controller_state':
            modes = [r[-1] for r in data]
            data = [r[:-1] for r in data]
        arr = np.array(data, dtype=float)
        for i, name in enumerate(names):
            cols[name] = arr[:, i]
    return Recording(path, cols, scen, counts, modes, np.array(scans_t) - t0,
                     np.array(scans_c) if scans_c else np.zeros((0, 16)), angles)
