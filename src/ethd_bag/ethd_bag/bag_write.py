"""
Write a run (the headless runner's log) as a rosbag2 bag with the graph's topics and types.

What goes where is :mod:`ethd_bag.schema`: every column and label of a tick into its message
field, the topic's constant fields, the header (stamp = the tick's time, the topic's frame) and
``seq`` (the tick, or the message's index in its stream: scans, finger states, contacts).
The bag's metadata carries the scenario (``custom_data['ethd.scenario']``, YAML) so analysis
can name it, and the namespace (``ethd.namespace``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys.store import Typestore
import yaml

from ethd_bag.schema import (
    NAMESPACE_KEY,
    PROXIMITY,
    SCENARIO_KEY,
    STREAMS,
    TOPICS,
    Enum,
    Stream,
    Topic,
    label_path,
    normalise_namespace,
    parse_path,
    resolve,
)
from ethd_bag.typestore import typestore

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
_NUMPY = {'bool': np.bool_, 'int8': np.int8, 'uint8': np.uint8, 'int16': np.int16,
          'uint16': np.uint16, 'int32': np.int32, 'uint32': np.uint32, 'int64': np.int64,
          'uint64': np.uint64, 'float32': np.float32, 'float64': np.float64}


class RunLog(Protocol):
    """What the writer needs of a run: per-tick columns and labels, the streams, the scans."""

    ticks: Mapping[str, np.ndarray]
    labels: Mapping[str, Sequence[str]]
    streams: Mapping[str, Stream]   # topic name -> its stream (schema.STREAMS)
    scan_t: np.ndarray
    scan_counts: np.ndarray
    angles: np.ndarray
    ring_radius: float


def _cast(base: str) -> Callable[[Any], Any]:
    if base == 'bool':
        return bool
    if base == 'string':
        return str
    if base.startswith(('int', 'uint', 'byte', 'char')):
        return int
    return float


def _default(ts: Typestore, msgtype: str) -> Any:
    """A message of ``msgtype`` with every field zero / empty."""
    _, fields = ts.fielddefs[msgtype]
    kw: dict[str, Any] = {}
    for name, (nodetype, detail) in fields:
        if nodetype == Nodetype.NAME:
            kw[name] = _default(ts, detail)
        elif nodetype == Nodetype.BASE:
            kw[name] = '' if detail[0] == 'string' else _cast(detail[0])(0)
        else:  # array or sequence
            (elem_type, elem), size = detail
            if elem_type == Nodetype.BASE and elem[0] in _NUMPY:
                kw[name] = np.zeros(size if nodetype == Nodetype.ARRAY else 0, _NUMPY[elem[0]])
            else:
                kw[name] = []
    return ts.types[msgtype](**kw)


class _Fields:
    """Sets a topic's schema fields on one reused message object."""

    def __init__(self, ts: Typestore, topic: Topic) -> None:
        self.topic = topic
        self.msg = _default(ts, topic.msgtype)
        consts, fields = ts.fielddefs[topic.msgtype]
        self._types = {name: (nodetype, detail) for name, (nodetype, detail) in fields}
        self._consts = {name: value for name, _, value in consts}
        for top, value in topic.constants.items():
            if self._types[top][0] in (Nodetype.ARRAY, Nodetype.SEQUENCE):
                self.set_array(top, list(value))
            else:
                setattr(self.msg, top, value)
        self.has_seq = topic.seq and 'seq' in self._types

    def set_array(self, top: str, values: list[Any]) -> None:
        """Set the array field ``top`` (numpy array of its element type, or a list)."""
        (elem_type, elem), _ = self._types[top][1]
        if elem_type == Nodetype.BASE and elem[0] in _NUMPY:
            setattr(self.msg, top, np.asarray(values, dtype=_NUMPY[elem[0]]))
        else:
            setattr(self.msg, top, list(values))

    def setter(self, path: str, enum: Enum | None = None) -> Callable[[Any], None]:
        """A function that stores one value (column or label) at ``path``."""
        top, sub = parse_path(path)
        nodetype, detail = self._types[top]
        if enum is not None:
            codes = {label: self._consts[name] for label, name in enum.constants.items()}
            return lambda v: setattr(self.msg, top, codes[v])
        if sub is None:
            cast = _cast(detail[0]) if nodetype == Nodetype.BASE else (lambda v: v)
            return lambda v: setattr(self.msg, top, cast(v))
        if isinstance(sub, str):
            return lambda v: setattr(getattr(self.msg, top), sub, float(v))
        raise ValueError(f'{path}: array elements are set together (set_array)')

    def arrays(self, paths: dict[str, str]) -> dict[str, list[tuple[int, str]]]:
        """Array fields of ``paths`` (column -> path): field -> [(index, column)]."""
        out: dict[str, list[tuple[int, str]]] = {}
        for col, path in paths.items():
            top, sub = parse_path(path)
            if isinstance(sub, int):
                out.setdefault(top, []).append((sub, col))
        return out

    def stamp(self, ts: Typestore, t_ns: int, seq: int) -> None:
        """Header stamp, frame and seq."""
        if self.topic.frame is not None:
            h = self.msg.header
            h.stamp = ts.types['builtin_interfaces/msg/Time'](
                sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)
            h.frame_id = self.topic.frame
        if self.has_seq:
            self.msg.seq = seq


def write_bag(log: RunLog, path: str | Path, storage: str = 'mcap',
              scenario: dict[str, Any] | None = None, namespace: str = '') -> Path:
    """
    Write ``log`` to a new bag directory ``path``.

    :param scenario: the scenario data, stored in the metadata (``ethd.scenario``).
    :param namespace: the topics' namespace ('' for the root, e.g. '/left').
    :return: ``path``.
    :raises FileExistsError: when ``path`` exists.
    """
    path = Path(path)
    if path.exists():
        raise FileExistsError(f'{path} exists already, not overwriting')
    ns = normalise_namespace(namespace)
    ts = typestore()
    T, L = log.ticks, log.labels
    n = len(T['t'])
    with Writer(path, version=9, storage_plugin=STORAGES[storage]) as writer:
        if scenario is not None:
            writer.set_custom_data(SCENARIO_KEY, yaml.safe_dump(scenario, sort_keys=False))
        writer.set_custom_data(NAMESPACE_KEY, ns or '/')
        conns = {t.name: writer.add_connection(resolve(t.name, ns), t.msgtype, typestore=ts)
                 for t in TOPICS}
        plans = [_plan(ts, topic, T, L) for topic in TOPICS if topic.per_tick]
        streams = [(_plan(ts, topic, log.streams[topic.name].columns,
                          log.streams[topic.name].labels), log.streams[topic.name].t)
                   for topic in STREAMS if topic.name in log.streams]
        next_msg = [0] * len(streams)
        scan = _Fields(ts, PROXIMITY)
        fields = PROXIMITY.columns  # the log's scan attributes -> fields
        scan.set_array(fields['angles'], list(log.angles))
        scan.setter(fields['ring_radius'])(log.ring_radius)
        j, n_scans = 0, len(log.scan_t)
        for k in range(n):
            t = float(T['t'][k])
            stamp = int(round(t * 1e9))
            while j < n_scans and log.scan_t[j] <= t + 1e-12:
                scan.stamp(ts, int(round(float(log.scan_t[j]) * 1e9)), j)
                scan.set_array(fields['scan_counts'], list(log.scan_counts[j]))
                writer.write(conns[PROXIMITY.name], stamp,
                             ts.serialize_cdr(scan.msg, PROXIMITY.msgtype))
                j += 1
            for i, (plan, times) in enumerate(streams):
                while next_msg[i] < len(times) and times[next_msg[i]] <= t + 1e-12:
                    m = next_msg[i]
                    _write(writer, conns, ts, plan, int(round(float(times[m]) * 1e9)), m,
                           stamp)
                    next_msg[i] += 1
            for plan in plans:
                _write(writer, conns, ts, plan, stamp, k, stamp)
    return path


_Plan = tuple[_Fields, list[tuple[Callable[[Any], None], Any]], list[tuple[str, list[Any]]]]


def _plan(ts: Typestore, topic: Topic, cols: Mapping[str, Any],
          labels: Mapping[str, Any]) -> _Plan:
    """How one topic's messages are filled from its columns and labels."""
    f = _Fields(ts, topic)
    scalars = [(f.setter(p), cols[c]) for c, p in topic.columns.items()
               if not isinstance(parse_path(p)[1], int)]
    scalars += [(f.setter(label_path(s), s if isinstance(s, Enum) else None), labels[c])
                for c, s in topic.labels.items()]
    arrays = [(top, [cols[c] for _, c in sorted(items)])
              for top, items in f.arrays(topic.columns).items()]
    return f, scalars, arrays


def _write(writer: Writer, conns: dict[str, Any], ts: Typestore, plan: _Plan, stamp: int,
           k: int, bag_time: int) -> None:
    """Write row ``k`` of a plan's columns as one message stamped ``stamp`` (ns)."""
    f, scalars, arrays = plan
    f.stamp(ts, stamp, k)
    for put, values in scalars:
        put(values[k])
    for top, cols in arrays:
        f.set_array(top, [c[k] for c in cols])
    writer.write(conns[f.topic.name], bag_time, ts.serialize_cdr(f.msg, f.topic.msgtype))
