"""
What the view shows, as plain data: one :class:`Snapshot` per frame and the plotted history.

The values are the columns of :mod:`ethd_bag.schema` (``ring_x``, ``ft_x``, ``true_x``, ...):
the live source takes them out of the messages by the schema's field paths
(:func:`columns_of`), the bag source reads them with the project's bag reader, so both show
the same thing. :class:`History` keeps the last seconds of the plotted series (F_t, F_e, and
β or S) in a fixed-size ring buffer. Pure: no rclpy, no matplotlib.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
import math
from typing import Any

import numpy as np

from ethd_bag.schema import (
    CONTACT,
    CONTROLLER_STATE,
    FINGER_TRUTH,
    STATUS_NAMES,
    Topic,
    parse_path,
)

#: ``ControllerState.status`` values (``STATUS_OK``, ``STATUS_STALE``, ``STATUS_INVALID``).

#: Schema columns of a snapshot, per topic.
STATE_COLUMNS = ('ring_x', 'ring_y', 'ctl_f_x', 'ctl_f_y', 'ft_x', 'ft_y', 'fe_x', 'fe_y',
                 'beta', 'switch_gain', 'status')
STATE_LABELS = ('mode', 'status_reason')
TRUTH_COLUMNS = ('true_x', 'true_y', 'true_radius')
CONTACT_COLUMNS = ('ve_finger_radius', 've_ring_radius')
NAN2 = (math.nan, math.nan)


def columns_of(msg: Any, topic: Topic, names: Sequence[str]) -> dict[str, Any]:
    """
    Schema columns or labels of one decoded message (rosbags or rclpy object).

    :param msg: the message.
    :param topic: its schema topic.
    :param names: column or label names of ``topic``.
    :return: name -> value (floats for columns, strings for labels).
    """
    out: dict[str, Any] = {}
    for name in names:
        path = topic.columns.get(name) or topic.labels[name]
        top, sub = parse_path(path if isinstance(path, str) else path.path)
        v = getattr(msg, top)
        if isinstance(sub, int):
            v = v[sub] if len(v) > sub else math.nan
        elif sub is not None:
            v = getattr(v, sub)
        out[name] = str(v) if name in topic.labels else float(v)
    return out


def state_columns(msg: Any) -> dict[str, Any]:
    """The snapshot's columns and labels of an ``ethd/controller_state`` message."""
    return columns_of(msg, CONTROLLER_STATE, STATE_COLUMNS + STATE_LABELS)


def truth_columns(msg: Any) -> dict[str, Any]:
    """The snapshot's columns of an ``ethd/finger_truth`` message."""
    return columns_of(msg, FINGER_TRUTH, TRUTH_COLUMNS)


def contact_columns(msg: Any) -> dict[str, Any]:
    """The snapshot's columns of an ``ethd/contact`` message."""
    return columns_of(msg, CONTACT, CONTACT_COLUMNS)


def gain(mode: str, beta: float, switch_gain: float) -> tuple[float, str]:
    """
    The law's gain and its symbol: β for the smooth law, S for the switch law.

    :return: (value, ``'β'`` or ``'S'``); an unknown mode takes whichever is finite.
    """
    if mode == 'smooth' or (mode != 'switch' and math.isfinite(beta)):
        return beta, 'β'
    return switch_gain, 'S'


def _pair(values: Mapping[str, float], x: str, y: str) -> tuple[float, float]:
    return float(values.get(x, math.nan)), float(values.get(y, math.nan))


@dataclass(frozen=True)
class Snapshot:
    """The state at one instant, in the base frame (m, N)."""

    t: float                                    # s, since the first tick
    ring: tuple[float, float] = NAN2            # ring centre (controller's, from encoders)
    finger: tuple[float, float] = NAN2          # finger estimate (the avatar's centre)
    truth: tuple[float, float] = NAN2           # true finger centre (sim only)
    truth_radius: float = math.nan
    finger_radius: float = math.nan             # avatar radius (virtual env's), NaN: unknown
    ring_radius: float = math.nan               # NaN: unknown
    ft: tuple[float, float] = NAN2              # F_t
    fe: tuple[float, float] = NAN2              # F_e
    beta: float = math.nan
    switch_gain: float = math.nan
    status: int = -1                            # -1: no controller state yet
    mode: str = ''
    reason: str = ''

    @classmethod
    def from_columns(cls, t: float, values: Mapping[str, Any]) -> Snapshot:
        """
        A snapshot of schema columns and labels (absent ones NaN / empty).

        :param t: s.
        :param values: column or label name -> value.
        """
        status = values.get('status', math.nan)
        return cls(t=float(t), ring=_pair(values, 'ring_x', 'ring_y'),
                   finger=_pair(values, 'ctl_f_x', 'ctl_f_y'),
                   truth=_pair(values, 'true_x', 'true_y'),
                   truth_radius=float(values.get('true_radius', math.nan)),
                   finger_radius=float(values.get('ve_finger_radius', math.nan)),
                   ring_radius=float(values.get('ve_ring_radius', math.nan)),
                   ft=_pair(values, 'ft_x', 'ft_y'), fe=_pair(values, 'fe_x', 'fe_y'),
                   beta=float(values.get('beta', math.nan)),
                   switch_gain=float(values.get('switch_gain', math.nan)),
                   status=int(status) if math.isfinite(status) else -1,
                   mode=str(values.get('mode', '')),
                   reason=str(values.get('status_reason', '')))

    @property
    def status_name(self) -> str:
        """``OK``, ``STALE``, ``INVALID``, ``?`` (unknown value) or ``no data``."""
        return 'no data' if self.status < 0 else STATUS_NAMES.get(self.status, '?')

    @property
    def gain(self) -> tuple[float, str]:
        """β (smooth) or S (switch), and its symbol."""
        return gain(self.mode, self.beta, self.switch_gain)


@dataclass(frozen=True)
class Series:
    """The plotted history: times relative to now (s, <= 0) and the values."""

    dt: np.ndarray
    ft: np.ndarray      # N, |F_t|
    fe: np.ndarray      # N, |F_e|
    gain: np.ndarray    # β or S


def empty_series() -> Series:
    """A series of no samples."""
    z = np.zeros(0)
    return Series(z, z, z, z)


def window(t: np.ndarray, ft: np.ndarray, fe: np.ndarray, g: np.ndarray, now: float,
           span: float, max_points: int) -> Series:
    """
    The samples in ``[now - span, now]``, thinned to at most ``max_points`` (every k-th).

    :param t: s, increasing.
    """
    lo = int(np.searchsorted(t, now - span, side='left'))
    hi = int(np.searchsorted(t, now, side='right'))
    step = max(1, math.ceil((hi - lo) / max(1, max_points)))
    sl = slice(lo, hi, step)
    return Series(t[sl] - now, ft[sl], fe[sl], g[sl])


@dataclass
class History:
    """
    Ring buffer of the plotted series: time, |F_t|, |F_e| and the gain (β or S).

    A sample older than the newest one starts a new history (a new run, a bag seek).
    """

    capacity: int = 20000
    _buf: np.ndarray = field(init=False, repr=False)
    _n: int = field(init=False, default=0)      # samples held
    _head: int = field(init=False, default=0)   # next write index

    def __post_init__(self) -> None:
        if self.capacity < 2:
            raise ValueError('History: capacity must be at least 2')
        self._buf = np.zeros((4, self.capacity))

    def __len__(self) -> int:
        return self._n

    def clear(self) -> None:
        """Forget every sample."""
        self._n = self._head = 0

    @property
    def last_t(self) -> float:
        """s, newest sample's time (NaN when empty)."""
        return float(self._buf[0, self._head - 1]) if self._n else math.nan

    def append(self, t: float, ft: tuple[float, float], fe: tuple[float, float],
               g: float) -> None:
        """Add a sample: t (s), F_t and F_e (N, vectors), gain."""
        if self._n and t < self.last_t:
            self.clear()
        self._buf[:, self._head] = (t, math.hypot(*ft), math.hypot(*fe), g)
        self._head = (self._head + 1) % self.capacity
        self._n = min(self._n + 1, self.capacity)

    def arrays(self) -> np.ndarray:
        """The samples in time order: rows t, |F_t|, |F_e|, gain."""
        if self._n < self.capacity:
            return self._buf[:, :self._n].copy()
        return np.roll(self._buf, -self._head, axis=1)

    def series(self, now: float, span: float, max_points: int = 2000) -> Series:
        """The last ``span`` s before ``now``, thinned to ``max_points``."""
        if not self._n:
            return empty_series()
        a = self.arrays()
        return window(a[0], a[1], a[2], a[3], now, span, max_points)


def nice_ceiling(value: float, floor: float = 1e-3) -> float:
    """
    The smallest of 1, 2, 5 x 10^k not below ``value`` (an axis limit that changes seldom).

    :param floor: the least result (also for NaN or non-positive values).
    """
    if not math.isfinite(value) or value <= floor:
        return floor
    k = math.floor(math.log10(value))
    for m in (1.0, 2.0, 5.0, 10.0):
        c = m * 10.0 ** k
        if c >= value * (1 - 1e-12):
            return c
    return 10.0 ** (k + 1)


class LiveData:
    """
    What has come from the topics: the plotted history and the latest values (thread-safe).

    The ROS side calls :meth:`add_state` for every controller state and :meth:`set_latest`
    with the latest truth and contact columns; the window takes a :meth:`frame`. Times are
    the stamps' (s) from the first one; a stamp earlier than the last starts over (a new run).
    """

    def __init__(self, capacity: int = 20000) -> None:
        """:param capacity: samples of history kept (20 s at 1 kHz)."""
        import threading
        self._lock = threading.Lock()
        self.history = History(capacity)
        self._t0 = math.nan
        self._state: dict[str, Any] = {}
        self._t = math.nan
        self._latest: dict[str, Any] = {}
        self.count = 0

    def add_state(self, stamp: float, values: Mapping[str, Any]) -> None:
        """A controller state stamped ``stamp`` (s) with its :func:`state_columns`."""
        with self._lock:
            if not math.isfinite(self._t0) or stamp - self._t0 < self.history.last_t:
                self._t0 = stamp
                self.history.clear()
            t = stamp - self._t0
            g, _ = gain(str(values.get('mode', '')), values.get('beta', math.nan),
                        values.get('switch_gain', math.nan))
            self.history.append(t, _pair(values, 'ft_x', 'ft_y'),
                                _pair(values, 'fe_x', 'fe_y'), g)
            self._state = dict(values)
            self._t = t
            self.count += 1

    def set_latest(self, values: Mapping[str, Any]) -> None:
        """The latest truth / contact columns (they replace the previous ones)."""
        with self._lock:
            self._latest.update(values)

    @property
    def has_data(self) -> bool:
        """A controller state has come."""
        return self.count > 0

    def frame(self, span: float, max_points: int = 2000) -> tuple[Snapshot, Series]:
        """The snapshot now and the last ``span`` s of the series."""
        with self._lock:
            if not self.count:
                return Snapshot(t=math.nan, **_latest_only(self._latest)), empty_series()
            snap = Snapshot.from_columns(self._t, {**self._latest, **self._state})
            return snap, self.history.series(self._t, span, max_points)


def _latest_only(values: Mapping[str, Any]) -> dict[str, Any]:
    """Snapshot fields known before any controller state: the true finger."""
    return {'truth': _pair(values, 'true_x', 'true_y'),
            'truth_radius': float(values.get('true_radius', math.nan))}
