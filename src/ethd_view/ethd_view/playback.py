"""
Replaying a bag: the recording as frames, and the play/pause/seek/step state of the controls.

:class:`BagFrames` turns an :class:`ethd_bag.bag_read.Recording` (the project's bag reader)
into the view's snapshots and plotted series at any time; :class:`Playback` is the clock the
play/pause button, the time slider and the step keys move. Pure: no rclpy, no matplotlib.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from ethd_bag.schema import CONTACT
from ethd_view.model import (
    CONTACT_COLUMNS,
    STATE_COLUMNS,
    STATE_LABELS,
    TRUTH_COLUMNS,
    Series,
    Snapshot,
    gain,
    window,
)


@dataclass
class Playback:
    """
    The replay clock: time in the bag (s, from its first tick), playing or paused, rate.

    Playing advances by ``rate`` x the wall time; it pauses at the end, and playing again from
    the end starts over. Seeking and stepping keep to [0, duration]; a step pauses.
    """

    duration: float
    t: float = 0.0
    playing: bool = True
    rate: float = 1.0
    step_size: float = 0.05   # s of bag time per step

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and self.duration >= 0):
            raise ValueError(f'Playback: bad duration {self.duration!r}')
        if not (math.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f'Playback: rate must be > 0, got {self.rate!r}')
        self.seek(self.t)

    @property
    def at_end(self) -> bool:
        """At the last tick."""
        return self.t >= self.duration

    def advance(self, wall_dt: float) -> float:
        """
        Move on by ``wall_dt`` s of wall time if playing; pause at the end.

        :return: the new time.
        """
        if self.playing and wall_dt > 0:
            self.t = min(self.duration, self.t + self.rate * wall_dt)
            if self.at_end:
                self.playing = False
        return self.t

    def toggle(self) -> bool:
        """Play/pause; playing from the end starts over. :return: playing."""
        if not self.playing and self.at_end:
            self.t = 0.0
        self.playing = not self.playing
        return self.playing

    def seek(self, t: float) -> float:
        """Go to ``t`` s (clamped; NaN: stay). :return: the new time."""
        if math.isfinite(t):
            self.t = min(self.duration, max(0.0, float(t)))
        return self.t

    def step(self, n: int = 1) -> float:
        """Pause and move ``n`` steps (negative: back). :return: the new time."""
        self.playing = False
        return self.seek(self.t + n * self.step_size)


class BagFrames:
    """A recording as the view's frames: the snapshot and the series at any time."""

    def __init__(self, columns: dict[str, np.ndarray], labels: dict[str, list[str]]) -> None:
        """
        Frames of per-tick columns.

        :param columns: per-tick schema columns, ``t`` (s, increasing) among them.
        :param labels: per-tick labels (``mode``, ``status_reason``).
        :raises ValueError: no ticks.
        """
        self.t = np.asarray(columns['t'], dtype=float)
        if not len(self.t):
            raise ValueError('the recording holds no ticks')
        n = len(self.t)
        nan = np.full(n, np.nan)
        names = STATE_COLUMNS + TRUTH_COLUMNS + CONTACT_COLUMNS
        self.columns = {c: np.asarray(columns.get(c, nan), dtype=float) for c in names}
        self.labels = {c: list(labels.get(c, [''] * n)) for c in STATE_LABELS}
        c = self.columns
        self._ft = np.hypot(c['ft_x'], c['ft_y'])
        self._fe = np.hypot(c['fe_x'], c['fe_y'])
        modes = self.labels['mode']
        self._gain = np.array([gain(m, b, s)[0]
                               for m, b, s in zip(modes, c['beta'], c['switch_gain'])])

    @classmethod
    def from_recording(cls, rec: Any) -> BagFrames:
        """
        From an :class:`ethd_bag.bag_read.Recording`.

        The avatars' radii come from the ``ethd/contact`` stream (300 Hz), each tick taking
        the newest contact at or before it.
        """
        cols = dict(rec.columns)
        contact = getattr(rec, 'streams', {}).get(CONTACT.name)
        if contact is not None and len(contact):
            t = np.asarray(cols['t'], dtype=float)
            i = np.searchsorted(contact.t, t + 1e-9, side='right') - 1
            for c in CONTACT_COLUMNS:
                held = contact.columns[c][np.maximum(i, 0)]
                cols[c] = np.where(i >= 0, held, np.nan)
        return cls(cols, rec.labels)

    @property
    def duration(self) -> float:
        """s, time of the last tick."""
        return float(self.t[-1])

    def index_at(self, t: float) -> int:
        """The last tick at or before ``t`` (the first before the first tick)."""
        return max(0, int(np.searchsorted(self.t, t, side='right')) - 1)

    def snapshot(self, t: float) -> Snapshot:
        """The state shown at ``t`` s: the last tick's."""
        k = self.index_at(t)
        values: dict[str, Any] = {name: col[k] for name, col in self.columns.items()}
        values.update({name: lab[k] for name, lab in self.labels.items()})
        return Snapshot.from_columns(float(self.t[k]), values)

    def series(self, t: float, span: float, max_points: int = 2000) -> Series:
        """The plotted series of the ``span`` s up to ``t``."""
        return window(self.t, self._ft, self._fe, self._gain, t, span, max_points)
