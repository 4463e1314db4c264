"""
Loop latency statistics of a real-time run: a fixed histogram, constant memory for any length.

Pure Python + numpy (no rclpy): the sim (in the motor driver's place) adds, for every torque
command, the time from the sample it was computed from (its stamp) to its arrival.
"""

from __future__ import annotations

import math

import numpy as np

BIN = 50e-6        # s, histogram resolution
TOP = 0.2          # s, last bin: everything slower


class LatencyStats:
    """Latencies since the start and since the last :meth:`window` call."""

    def __init__(self) -> None:
        """Empty statistics."""
        self.bins = int(TOP / BIN) + 1
        self.total = np.zeros(self.bins, dtype=np.int64)
        self.recent = np.zeros(self.bins, dtype=np.int64)
        self.max_total = 0.0
        self.max_recent = 0.0

    def add(self, seconds: float) -> None:
        """One latency (negative or NaN values, from a foreign clock, are ignored)."""
        if not seconds >= 0.0:
            return
        i = min(int(seconds / BIN), self.bins - 1)
        self.total[i] += 1
        self.recent[i] += 1
        self.max_total = max(self.max_total, seconds)
        self.max_recent = max(self.max_recent, seconds)

    @staticmethod
    def _summary(hist: np.ndarray, peak: float) -> dict[str, float]:
        n = int(hist.sum())
        if n == 0:
            return {'n': 0, 'p50_ms': math.nan, 'p99_ms': math.nan, 'max_ms': math.nan}
        cum = np.cumsum(hist)
        # upper edge of the bin holding the quantile: never under-reports
        q = {f'p{p}_ms': float((np.searchsorted(cum, p / 100 * n) + 1) * BIN * 1e3)
             for p in (50, 99)}
        return {'n': n, **q, 'max_ms': peak * 1e3}

    def overall(self) -> dict[str, float]:
        """n, p50, p99 (upper bin edges, ms) and max (ms) since the start."""
        return self._summary(self.total, self.max_total)

    def window(self) -> dict[str, float]:
        """The same since the last call; starts a new window."""
        out = self._summary(self.recent, self.max_recent)
        self.recent[:] = 0
        self.max_recent = 0.0
        return out
