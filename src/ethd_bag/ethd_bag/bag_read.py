"""
Read a bag of the graph or of the headless runner back into per-tick columns.

The columns and labels are those of :mod:`ethd_bag.schema` that the bag's topics carry, each
aligned on the ticks of ``ethd/controller_state``; messages of the other 1 kHz topics are matched
to those ticks by header stamp. The streams of their own rate (the finger states and the
contacts, 300 Hz) are read into :attr:`Recording.streams`, a row per message. The topics may
be in a namespace (``/left/ethd/...``): the one stored in the bag's metadata
(``ethd.namespace``) or the one its topics show.

Foreign data does not stop the analysis: a message of another type on a topic, one that cannot
be decoded, with an array field too short, or a scan whose sensor count differs from the other
scans' is skipped and counted in :attr:`Recording.skipped`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader
import yaml

from ethd_bag.errors import BagError, bag_error
from ethd_bag.schema import (
    NAMESPACE_KEY,
    PROXIMITY,
    REQUIRED,
    SCENARIO_KEY,
    STREAMS,
    TICK_TOPIC,
    Enum,
    Stream,
    Topic,
    label_path,
    namespaces_of,
    normalise_namespace,
    parse_path,
    resolve,
    tick_topics,
)
from ethd_bag.typestore import typestore
from ethd_device.errors import ConfigError


@dataclass
class Recording:
    """A bag's contents as columns."""

    path: Path
    columns: dict[str, np.ndarray]
    scenario: dict[str, Any] | None
    counts: dict[str, int] = field(default_factory=dict)   # messages per topic (absolute)
    labels: dict[str, list[str]] = field(default_factory=dict)
    scan_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    scan_counts: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    angles: np.ndarray = field(default_factory=lambda: np.zeros(0))
    namespace: str = ''
    #: messages left out, per topic: reason -> count
    skipped: dict[str, dict[str, int]] = field(default_factory=dict)
    #: s, the stamp of the first tick: ``columns['t']`` counts from it (real-time bags carry
    #: wall-clock stamps, lockstep bags sim time)
    t0: float = 0.0
    #: topic name (relative) -> its stream (``schema.STREAMS``), times relative to ``t0``
    streams: dict[str, Stream] = field(default_factory=dict)

    @property
    def modes(self) -> list[str]:
        """The controller's mode at each tick."""
        return self.labels.get('mode', [])

    def skipped_summary(self) -> list[str]:
        """One line per topic with skipped messages (empty: none)."""
        return [f'{topic}: skipped {sum(r.values())} message(s): '
                + ', '.join(f'{n} {why}' for why, n in sorted(r.items()))
                for topic, r in sorted(self.skipped.items())]


class _Bad(Exception):
    """A message that does not fit the schema (the text says why)."""


def _getter(path: str) -> Callable[[Any], Any]:
    top, sub = parse_path(path)
    if sub is None:
        return lambda m: getattr(m, top)
    if isinstance(sub, int):
        def element(m: Any) -> Any:
            arr = getattr(m, top)
            if len(arr) <= sub:
                raise _Bad(f'{top}[] shorter than {sub + 1}')
            return arr[sub]
        return element
    return lambda m: getattr(getattr(m, top), sub)


class _Rows:
    """Takes one topic's columns and labels out of its decoded messages."""

    def __init__(self, topic: Topic, consts: list[tuple[str, str, Any]]) -> None:
        self.topic = topic
        self.cols = [_getter(p) for p in topic.columns.values()]
        value_of = {name: value for name, _, value in consts}
        self.labels: list[tuple[Callable[[Any], Any], dict[Any, str] | None]] = []
        for spec in topic.labels.values():
            names = {value_of[c]: label for label, c in spec.constants.items()} \
                if isinstance(spec, Enum) else None
            self.labels.append((_getter(label_path(spec)), names))
        self.rows: dict[float, tuple[tuple[float, ...], tuple[str, ...]]] = {}

    def add(self, msg: Any) -> None:
        values = tuple(float(g(msg)) for g in self.cols)
        labels = tuple(str(g(msg)) if names is None else names.get(g(msg), str(g(msg)))
                       for g, names in self.labels)
        self.rows[round(_stamp(msg), 6)] = (values, labels)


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


def bag_custom(path: str | Path) -> dict[str, str]:
    """The custom data of a bag's metadata (empty if none or unreadable)."""
    try:
        info = yaml.safe_load((Path(path) / 'metadata.yaml').read_text())
        custom = info['rosbag2_bagfile_information'].get('custom_data') or {}
    except (OSError, KeyError, TypeError, AttributeError, yaml.YAMLError):
        return {}
    return {str(k): str(v) for k, v in custom.items()} if isinstance(custom, dict) else {}


def bag_scenario(path: str | Path) -> dict[str, Any] | None:
    """The scenario stored in a bag's metadata (``custom_data['ethd.scenario']``), if any."""
    text = bag_custom(path).get(SCENARIO_KEY)
    try:
        scen = yaml.safe_load(text) if text is not None else None
    except yaml.YAMLError:
        return None
    return scen if isinstance(scen, dict) else None


def bag_namespace(path: str | Path, topics: Iterable[str]) -> str:
    """
    The namespace of the graph a bag recorded.

    It is the metadata's ``ethd.namespace`` if the bag holds that graph's topics, else the one
    namespace its topics show.

    :param topics: the bag's topics.
    :raises BagError: the topics hold graphs of several namespaces.
    """
    topics = set(topics)
    stored = bag_custom(path).get(NAMESPACE_KEY)
    if stored is not None:
        try:
            ns = normalise_namespace(stored)
        except ConfigError:
            ns = None
        if ns is not None and resolve(TICK_TOPIC, ns) in topics:
            return ns
    found = namespaces_of(topics)
    if len(found) > 1:
        raise BagError(f'{path}: holds the graphs of several namespaces '
                       f'({", ".join(n or "/" for n in found)}); name one')
    return found[0] if found else ''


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


def read_recording(path: str | Path, namespace: str | None = None) -> Recording:
    """
    Read the analysis columns of a bag.

    :param namespace: the graph's namespace in the bag (default: stored or detected).
    :raises BagError: unreadable, truncated or corrupted bag, or a required topic missing.
    """
    path = Path(path)
    reader = _reader(path)
    try:
        topics = {c.topic for c in reader.connections}
        ns = bag_namespace(path, topics) if namespace is None else normalise_namespace(namespace)
        missing = [resolve(t, ns) for t in REQUIRED if resolve(t, ns) not in topics]
        if missing:
            raise BagError(f'{path}: lacks topic(s) {", ".join(missing)} needed for analysis')
        ts = typestore()
        by_topic: dict[str, Topic] = {resolve(t.name, ns): t
                                      for t in (*tick_topics(), *STREAMS)}
        scan_topic = resolve(PROXIMITY.name, ns)
        rows = {name: _Rows(t, ts.fielddefs[t.msgtype][0]) for name, t in by_topic.items()}
        scans: list[tuple[float, np.ndarray, np.ndarray]] = []
        counts: dict[str, int] = {}
        skipped: dict[str, Counter] = {}

        def skip(topic: str, why: str) -> None:
            skipped.setdefault(topic, Counter())[why] += 1

        try:
            for conn, _ts, raw in reader.messages():
                top = conn.topic
                counts[top] = counts.get(top, 0) + 1
                if top not in by_topic and top != scan_topic:
                    continue
                want = PROXIMITY.msgtype if top == scan_topic else by_topic[top].msgtype
                if conn.msgtype != want:
                    skip(top, f'of type {conn.msgtype}')
                    continue
                try:
                    msg = reader.deserialize(raw, conn.msgtype)
                except Exception:  # a foreign definition under the same type name
                    skip(top, 'undecodable')
                    continue
                try:
                    if top == scan_topic:
                        scans.append((_stamp(msg), np.asarray(msg.counts),
                                      np.asarray(msg.angles)))
                    else:
                        rows[top].add(msg)
                except _Bad as exc:
                    skip(top, str(exc))
                except (TypeError, ValueError, AttributeError):
                    skip(top, 'with fields of the wrong kind')
        except Exception as exc:
            raise bag_error(path, 'truncated or corrupted', exc) from None
    finally:
        reader.close()
    ticks = sorted(rows[resolve(TICK_TOPIC, ns)].rows)
    if not ticks:
        raise BagError(f'{path}: {resolve(TICK_TOPIC, ns)} holds no messages')
    t0 = ticks[0]  # times relative to the first tick (real-time bags carry wall-clock stamps)
    cols: dict[str, np.ndarray] = {'t': np.array(ticks) - t0}
    labels: dict[str, list[str]] = {}
    streams: dict[str, Stream] = {}
    for name, r in rows.items():
        if name not in topics:
            continue
        if not r.topic.per_tick:
            streams[r.topic.name] = _stream(r, t0)
            continue
        t = r.topic
        nan = ((np.nan,) * len(t.columns), ('',) * len(t.labels))
        data = [r.rows.get(k, nan) for k in ticks]
        arr = np.array([d[0] for d in data], dtype=float).reshape(len(ticks), len(t.columns))
        for i, c in enumerate(t.columns):
            cols[c] = arr[:, i]
        for i, c in enumerate(t.labels):
            labels[c] = [d[1][i] for d in data]
    scan_t, scan_counts, angles = _good_scans(scans, lambda why: skip(scan_topic, why))
    return Recording(path, cols, bag_scenario(path), counts, labels, scan_t - t0, scan_counts,
                     angles, ns, {k: dict(v) for k, v in skipped.items()}, float(t0), streams)


def _stream(r: _Rows, t0: float) -> Stream:
    """A stream's rows, in stamp order, with times relative to ``t0``."""
    stamps = sorted(r.rows)
    t = r.topic
    arr = np.array([r.rows[k][0] for k in stamps], dtype=float).reshape(len(stamps),
                                                                        len(t.columns))
    return Stream(np.array(stamps, dtype=float) - t0,
                  {c: arr[:, i] for i, c in enumerate(t.columns)},
                  {c: [r.rows[k][1][i] for k in stamps] for i, c in enumerate(t.labels)})


def _good_scans(scans: list[tuple[float, np.ndarray, np.ndarray]],
                skip: Callable[[str], None]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    The scans with the sensor count most scans have (and as many angles as counts).

    :return: stamps (s), counts (one row per scan), the angles of the last good scan.
    """
    sizes = Counter(len(c) for _, c, a in scans if len(c) == len(a))
    n = sizes.most_common(1)[0][0] if sizes else 0
    good = []
    for s in scans:
        if len(s[1]) != len(s[2]):
            skip(f'with {len(s[1])} counts but {len(s[2])} angles')
        elif len(s[1]) != n:
            skip(f'of {len(s[1])} sensors among scans of {n}')
        else:
            good.append(s)
    if not good:
        return np.zeros(0), np.zeros((0, n)), np.zeros(n)
    return (np.array([s[0] for s in good]), np.array([s[1] for s in good]), good[-1][2])
