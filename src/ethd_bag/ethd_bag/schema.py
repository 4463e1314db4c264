"""
The one schema of the recorded data: per topic its message type, header frame and columns.

A *column* is one number per control tick (numpy arrays of equal length: ``RunLog.ticks`` of
the headless runner, ``Recording.columns`` of a bag, the re-run's output); a *label* is one
string per tick (``mode``, object ids, the estimator method). Each is declared once here with the
message field it lives in, as a field path: ``'position[0]'`` (element 0 of an array field),
``'position_base.x'`` (a nested message's field), ``'valid'``. Everything else follows from it:

- the headless runner (and the re-run) hand :class:`TickColumns` what each node would publish,
  as message-shaped values (``{'position_base': (x, y), 'valid': True, ...}``), and the
  columns are taken out of them by these paths;
- the bag writer sets these fields (plus :attr:`Topic.constants`, the header and ``seq``);
- the bag reader reads these fields back into the same columns.

Topic names are *relative* ROS names: a graph started with ``-r __ns:=/left`` publishes
``/left/ethd/finger`` (:func:`resolve`); ``/clock`` stays global. Pure: no rclpy, no rosbags.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
import re
from typing import Any

import numpy as np

from ethd_device.errors import ConfigError


@dataclass(frozen=True)
class Enum:
    """A label stored in an integer field as one of the message's named constants."""

    path: str                     # the field, e.g. 'method'
    constants: dict[str, str]     # label -> constant name of the message type


@dataclass(frozen=True)
class Topic:
    """One topic of the graph that the analysis records."""

    name: str                     # relative ROS name
    msgtype: str
    frame: str | None             # header frame_id (None: no header)
    columns: dict[str, str] = field(default_factory=dict)   # column -> field path
    labels: dict[str, str | Enum] = field(default_factory=dict)  # label -> field path or Enum
    constants: dict[str, Any] = field(default_factory=dict)  # field -> value the writer sets
    seq: bool = False             # a ``uint32 seq`` right after the header, +1 per message
    per_tick: bool = True         # False: its own stream (the scans, the finger states, ...)


JOINT_NAMES = ('joint1', 'joint2')
_POINTS = {'x': 0, 'y': 1, 'z': 2}

#: The scans, at 300 Hz: written from and read into ``scan_t``, ``scan_counts`` (one row per
#: scan), ``angles`` and ``ring_radius`` (the last scan's), not per-tick columns.
PROXIMITY = Topic('ethd/proximity', 'ethd_msgs/msg/ProximityScan', 'ring', seq=True,
                  per_tick=False, columns={'scan_counts': 'counts', 'angles': 'angles',
                                           'ring_radius': 'ring_radius'})
JOINT_STATES = Topic(
    'joint_states', 'sensor_msgs/msg/JointState', 'base',
    columns={'q1': 'position[0]', 'q2': 'position[1]', 'dq1': 'velocity[0]',
             'dq2': 'velocity[1]', 'effort1': 'effort[0]', 'effort2': 'effort[1]'},
    constants={'name': JOINT_NAMES})
#: The finger estimator's Kalman state, once per scan (300 Hz): a stream of its own.
FINGER = Topic(
    'ethd/finger', 'ethd_msgs/msg/FingerState', 'base', seq=True, per_tick=False,
    columns={'f_valid': 'valid', 'f_rx': 'position_ring.x', 'f_ry': 'position_ring.y',
             'f_x': 'position_base.x', 'f_y': 'position_base.y', 'f_vx': 'velocity.x',
             'f_vy': 'velocity.y', 'f_radius': 'radius', 'f_age': 'measurement_age',
             'f_used': 'sensors_used', 'f_residual': 'fit_residual',
             'f_vrx': 'velocity_ring.x', 'f_vry': 'velocity_ring.y',
             'f_ring_x': 'ring_position.x', 'f_ring_y': 'ring_position.y',
             **{f'f_p{i}': f'covariance[{i}]' for i in range(16)}},
    labels={'f_method': Enum('method', {'polygon': 'METHOD_POLYGON',
                                        'circle_fit': 'METHOD_CIRCLE_FIT'}),
            'f_frame': Enum('frame', {'base': 'FRAME_BASE', 'ring': 'FRAME_RING'})})
#: The virtual environment's contact and local model, once per finger state: a stream.
CONTACT = Topic(
    'ethd/contact', 'ethd_msgs/msg/ContactState', 'base', seq=True, per_tick=False,
    columns={'ve_d_finger': 'd_finger', 've_d_ring': 'd_ring', 've_d_fc': 'd_finger_center',
             've_d_rc': 'd_ring_center', 've_nx': 'normal.x', 've_ny': 'normal.y',
             've_nrx': 'normal_ring.x', 've_nry': 'normal_ring.y', 've_px': 'closest_point.x',
             've_py': 'closest_point.y', 've_prx': 'closest_point_ring.x',
             've_pry': 'closest_point_ring.y', 've_finger_radius': 'finger_radius',
             've_ring_radius': 'ring_radius', 've_blend': 'blend_radius', 've_reach': 'reach',
             've_version': 'scene_version', 've_ramp_scale': 'ramp_scale',
             've_ramp_rate': 'ramp_rate'},
    labels={'ve_object': 'object_id', 've_object_ring': 'object_id_ring'})
#: ControllerState's status constants by value (STATUS_OK, _STALE, _INVALID, _TIMING)
STATUS_NAMES = {0: 'OK', 1: 'STALE', 2: 'INVALID', 3: 'TIMING'}
CONTROLLER_STATE = Topic(
    'ethd/controller_state', 'ethd_msgs/msg/ControllerState', 'base', seq=True,
    columns={'status': 'status', 'beta': 'beta', 'switch_gain': 'switch_gain',
             'd_f': 'd_finger', 'd_r': 'd_ring', 'dx_x': 'delta_x.x', 'dx_y': 'delta_x.y',
             'ft_x': 'tracking_force.x', 'ft_y': 'tracking_force.y', 'fe_x': 'env_force.x',
             'fe_y': 'env_force.y', 'ring_x': 'ring_position.x', 'ring_y': 'ring_position.y',
             'ctl_f_x': 'finger_position.x', 'ctl_f_y': 'finger_position.y',
             'tau1': 'torque[0]', 'tau2': 'torque[1]', 'saturated': 'saturated',
             'loop_delay': 'loop_delay', 'delay_bound': 'delay_bound',
             'rf_used': 'finger_radius_used', 'rf_est': 'finger_radius_estimate',
             'rf_conf': 'finger_radius_confidence', 'rf_weight': 'finger_radius_weight',
             'port_power': 'port_power', 'port_energy': 'port_energy',
             'passivity': 'passivity', 'pc_damping': 'passivity_damping',
             # the world the law saw: the local model's contacts, the extrapolated finger
             'c_d_fc': 'd_finger_center', 'c_d_rc': 'd_ring_center', 'c_nx': 'normal.x',
             'c_ny': 'normal.y', 'c_nrx': 'normal_ring.x', 'c_nry': 'normal_ring.y',
             'c_px': 'closest_point.x', 'c_py': 'closest_point.y',
             'c_prx': 'closest_point_ring.x', 'c_pry': 'closest_point_ring.y',
             'ctl_f_vx': 'finger_velocity.x', 'ctl_f_vy': 'finger_velocity.y',
             'ctl_m_age': 'measurement_age', 'ctl_ring_radius': 'ring_radius'},
    labels={'mode': 'mode', 'status_reason': 'status_reason',
            'rf_status': 'finger_radius_status', 'passivity_reason': 'passivity_reason',
            'c_object': 'object_id', 'c_object_ring': 'object_id_ring'})
JOINT_TORQUES = Topic(
    'ethd/joint_torques', 'sensor_msgs/msg/JointState', 'base',
    columns={'cmd_tau1': 'effort[0]', 'cmd_tau2': 'effort[1]'},
    constants={'name': JOINT_NAMES, 'position': (), 'velocity': ()})
FINGER_TRUTH = Topic(
    'ethd/finger_truth', 'ethd_msgs/msg/FingerTruth', 'base', seq=True,
    columns={'true_x': 'position.x', 'true_y': 'position.y', 'true_vx': 'velocity.x',
             'true_vy': 'velocity.y', 'true_radius': 'radius', 'fc_x': 'contact_force.x',
             'fc_y': 'contact_force.y', 'true_rx': 'position_ring.x',
             'true_ry': 'position_ring.y', 'true_ring_x': 'ring_position.x',
             'true_ring_y': 'ring_position.y', 'ref_x': 'reference.x', 'ref_y': 'reference.y'})

#: Every recorded topic, in the order a tick's messages are written.
TOPICS: tuple[Topic, ...] = (PROXIMITY, JOINT_STATES, FINGER, CONTACT, CONTROLLER_STATE,
                             JOINT_TORQUES, FINGER_TRUTH)
BY_NAME = {t.name: t for t in TOPICS}
#: The topic whose messages define the ticks of a recording (and its namespace).
TICK_TOPIC = CONTROLLER_STATE.name
#: Topics the analysis cannot do without (the finger-dependent metrics need the truth).
REQUIRED = (CONTROLLER_STATE.name, FINGER_TRUTH.name)
#: The streams of their own rate besides the scans: recorded per message, not per tick.
STREAMS: tuple[Topic, ...] = (FINGER, CONTACT)
#: Other topics of the graph: recorded, not analysed.
MARKERS = ('ethd/markers', 'visualization_msgs/msg/MarkerArray')
CLOCK = ('/clock', 'rosgraph_msgs/msg/Clock')
#: Key of the bag's custom data holding the namespace the graph ran in ('/' for none).
NAMESPACE_KEY = 'ethd.namespace'
SCENARIO_KEY = 'ethd.scenario'

_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')


def tick_topics() -> tuple[Topic, ...]:
    """The per-tick topics."""
    return tuple(t for t in TOPICS if t.per_tick)


def tick_columns(topics: Iterable[Topic] | None = None) -> tuple[str, ...]:
    """
    The per-tick columns: ``t`` (s) first, then every column of ``topics``.

    :param topics: default: every per-tick topic.
    """
    return ('t', *(c for t in (tick_topics() if topics is None else topics) for c in t.columns))


def tick_labels(topics: Iterable[Topic] | None = None) -> tuple[str, ...]:
    """The per-tick labels of ``topics`` (default: every per-tick topic)."""
    return tuple(c for t in (tick_topics() if topics is None else topics) for c in t.labels)


def label_path(spec: str | Enum) -> str:
    """The field path of a label."""
    return spec.path if isinstance(spec, Enum) else spec


@cache
def parse_path(path: str) -> tuple[str, str | int | None]:
    """
    Split a field path into its top field and what is taken from it.

    :return: ``('position', 0)`` for ``'position[0]'``, ``('position_base', 'x')`` for
        ``'position_base.x'``, ``('valid', None)`` for ``'valid'``.
    """
    m = re.fullmatch(r'(\w+)(?:\[(\d+)\]|\.(\w+))?', path)
    if not m:
        raise ValueError(f'bad field path {path!r}')
    top, index, sub = m.groups()
    return top, int(index) if index is not None else sub


def _value(fields: Mapping[str, Any], path: str) -> Any:
    """A field path's value in message-shaped values (points as (x, y[, z]) or objects)."""
    return _parsed_value(fields, *parse_path(path))


def _parsed_value(fields: Mapping[str, Any], top: str, sub: str | int | None) -> Any:
    v = fields[top]
    if sub is None:
        return v
    if type(sub) is int:
        return v[sub]
    kind = type(v)   # the common concrete types first: the ABC checks cost 1 us each
    if kind is tuple or kind is list:
        return v[_POINTS[sub]]
    if kind is dict or isinstance(v, Mapping):
        return v[sub]
    if isinstance(v, Sequence):
        return v[_POINTS[sub]]
    return getattr(v, sub)


class TickColumns:
    """
    Per-tick columns and labels, filled tick by tick from what each node publishes.

    ``add(k, t, {'joint_states': {'position': q, ...}, 'ethd/finger': {...}, ...})`` takes every
    column and label of those topics out of the message-shaped values by its field path.
    """

    def __init__(self, n: int, topics: Iterable[Topic] | None = None) -> None:
        """
        Columns of ``n`` ticks (zeros until filled) for ``topics``.

        :param topics: default: every per-tick topic.
        """
        self.topics = tuple(tick_topics() if topics is None else topics)
        names = tick_columns(self.topics)
        # one array, a column each (Fortran order: every column contiguous), filled a row a
        # tick: one assignment per tick instead of one per column
        self._table = np.zeros((n, len(names)), order='F')
        self.columns = {c: self._table[:, i] for i, c in enumerate(names)}
        self.labels: dict[str, list[str]] = {c: [''] * n for c in tick_labels(self.topics)}
        # paths parsed once: the headless runner fills these 4,500 times a scenario; per
        # topic, in the columns' order
        self._cols = [(t.name, tuple(parse_path(p) for p in t.columns.values()))
                      for t in self.topics]
        self._labels = [(t.name, self.labels[c], *parse_path(label_path(s)))
                        for t in self.topics for c, s in t.labels.items()]

    def add(self, k: int, t: float, published: Mapping[str, Mapping[str, Any]]) -> None:
        """
        Store tick ``k`` at time ``t`` (s).

        :param published: topic name -> its message's fields (every topic of this table).
        """
        value = _parsed_value
        row = [t]
        put = row.append
        for topic, paths in self._cols:
            fields = published[topic]
            for top, sub in paths:  # _parsed_value, its two common cases inline
                if sub is None:
                    put(fields[top])
                elif type(sub) is int:
                    put(fields[top][sub])
                else:
                    put(value(fields, top, sub))
        self._table[k] = row
        for topic, labels, top, sub in self._labels:
            labels[k] = str(value(published[topic], top, sub))


class StreamColumns:
    """
    One stream's columns and labels (a row per message), filled as its messages come.

    ``add(t, fields)`` stores a message of time ``t`` (s); :meth:`arrays` gives ``t`` and the
    columns as numpy arrays, the labels as lists.
    """

    def __init__(self, topic: Topic) -> None:
        """An empty stream of ``topic``."""
        self.topic = topic
        self._t: list[float] = []
        self._cols = [(c, *parse_path(p)) for c, p in topic.columns.items()]
        self._labels = [(c, *parse_path(label_path(s))) for c, s in topic.labels.items()]
        self._rows: list[tuple[float, ...]] = []
        self._lrows: list[tuple[str, ...]] = []

    def add(self, t: float, fields: Mapping[str, Any]) -> None:
        """Store one message: its time (s) and its fields (message-shaped values)."""
        self._t.append(t)
        value = _parsed_value
        self._rows.append(tuple([float(value(fields, top, sub)) for _, top, sub in self._cols]))
        self._lrows.append(tuple([str(value(fields, top, sub)) for _, top, sub in self._labels]))

    def arrays(self) -> Stream:
        """The stream so far."""
        n = len(self._t)
        arr = np.array(self._rows, dtype=float).reshape(n, len(self._cols))
        return Stream(np.array(self._t, dtype=float),
                      {c: arr[:, i] for i, (c, _, _) in enumerate(self._cols)},
                      {c: [r[i] for r in self._lrows] for i, (c, _, _) in
                       enumerate(self._labels)})


@dataclass
class Stream:
    """One stream of a run: message times (s), columns and labels, a row per message."""

    t: np.ndarray
    columns: dict[str, np.ndarray]
    labels: dict[str, list[str]]

    def __len__(self) -> int:
        """Messages."""
        return len(self.t)


def normalise_namespace(namespace: str | None) -> str:
    """
    A ROS namespace as used here: ``''`` for the root, else ``'/a'`` or ``'/a/b'``.

    :param namespace: ``''``, ``'/'``, ``'left'``, ``'/left'``, ``'/left/'``, ...
    :raises ConfigError: not a valid ROS namespace.
    """
    ns = (namespace or '').strip()
    tokens = ns.strip('/').split('/') if ns.strip('/') else []
    if any(not _TOKEN.fullmatch(p) for p in tokens):
        raise ConfigError(f"namespace {namespace!r}: expected names of letters, digits and '_' "
                          "separated by '/', e.g. /left")
    return ''.join(f'/{p}' for p in tokens)


def resolve(name: str, namespace: str = '') -> str:
    """
    The absolute name of a topic in a namespace (an absolute name stays as it is).

    :param name: a relative name (``ethd/finger``) or an absolute one (``/clock``).
    :param namespace: ``''`` / ``'/'`` (root) or e.g. ``'/left'``.
    """
    if name.startswith('/'):
        return name
    return f'{normalise_namespace(namespace)}/{name}'


def namespaces_of(topics: Iterable[str]) -> list[str]:
    """
    The namespaces a bag's topics hold a graph in (those with the tick topic), sorted.

    :return: e.g. ``['']`` for a root-namespace graph, ``['/left', '/right']`` for two graphs.
    """
    suffix = '/' + TICK_TOPIC
    return sorted(t[:-len(suffix)] for t in topics if t.endswith(suffix))
