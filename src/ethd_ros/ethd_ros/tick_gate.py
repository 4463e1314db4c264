"""
Lockstep tick gate: collect one tick's inputs by stamp, release the tick when all have come.

In lockstep (DESIGN.md section 5) every node is driven by the sim's ``/joint_states`` of step k
and must use the inputs stamped with the same step time. Messages of different topics arrive in
any order, so a node keeps them here, keyed by stamp (integer nanoseconds), and processes a tick
once every input it needs for that stamp is in. If an input never comes (its publisher died),
the tick is released after ``timeout`` seconds of wall time with that input listed as missing:
the node then reports it stale (the controller commands zero torque) and the sim advances.

Pure Python, no rclpy: the node passes its own wall-clock reading.
"""

from __future__ import annotations

from typing import Any, NamedTuple


class Tick(NamedTuple):
    """One released tick: its stamp, the inputs that came, the ones that did not."""

    stamp: int                      # ns
    inputs: dict[str, Any]
    missing: tuple[str, ...]


class TickGate:
    """Per-stamp input collection with a wall-clock timeout; releases ticks in stamp order."""

    def __init__(self, timeout: float, history: int = 1000) -> None:
        """
        Create a gate.

        :param timeout: s of wall time a tick waits for missing inputs before it is released.
        :param history: most pending stamps kept (older ones are dropped).
        """
        if not timeout > 0:
            raise ValueError('timeout must be > 0')
        self.timeout = timeout
        self.history = history
        self.last_done = -1                          # stamp of the last released tick
        self._pending: dict[int, dict[str, Any]] = {}
        self._open: dict[int, tuple[frozenset[str], float]] = {}
        self.timed_out = 0                           # ticks released with inputs missing
        self.late = 0                                # inputs dropped: their tick was released

    def open(self, stamp: int, required: frozenset[str] | set[str], now: float) -> str:
        """
        Announce tick ``stamp`` needing ``required`` inputs (besides the opener).

        :return: 'new'; 'duplicate' when the tick was already released (the sender retried:
            the node should re-send its output for it); 'pending' when already open.
        """
        if stamp <= self.last_done:
            return 'duplicate'
        if stamp in self._open:
            return 'pending'
        self._open[stamp] = (frozenset(required), now)
        self._pending.setdefault(stamp, {})
        return 'new'

    def put(self, name: str, stamp: int, value: Any) -> bool:
        """Store input ``name`` for ``stamp``; False when that tick is already released."""
        if stamp <= self.last_done:
            self.late += 1
            return False
        self._pending.setdefault(stamp, {})[name] = value
        if len(self._pending) > self.history:
            for old in sorted(self._pending)[:len(self._pending) - self.history]:
                self._pending.pop(old, None)
                self._open.pop(old, None)
        return True

    def pop(self, now: float) -> list[Tick]:
        """Release every complete or timed-out tick, oldest first (a waiting one blocks)."""
        out: list[Tick] = []
        for stamp in sorted(self._open):
            required, opened = self._open[stamp]
            inputs = self._pending.get(stamp, {})
            missing = tuple(sorted(required - inputs.keys()))
            if missing and now - opened < self.timeout:
                break
            if missing:
                self.timed_out += 1
            del self._open[stamp]
            self._pending.pop(stamp, None)
            self.last_done = stamp
            out.append(Tick(stamp, inputs, missing))
        for old in [s for s in self._pending if s <= self.last_done]:
            del self._pending[old]
        return out
