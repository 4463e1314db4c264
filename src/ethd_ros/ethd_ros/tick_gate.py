"""
Tick gate: collect one tick's inputs by stamp, release the tick when all have come.

Every node of the control chain is driven by the sim's ``joint_states`` of step k and uses the
inputs stamped with the same step time (lockstep and real time alike: the estimator stamps its
estimate with the joint state's stamp, the virtual environment its contact with the
estimate's). Messages of different topics arrive in any order, so a node keeps them here, keyed
by stamp (integer nanoseconds), and processes a tick once every input it needs for that stamp
is in. If an input never comes (its publisher died), the tick is released after ``timeout``
seconds of wall time with that input listed as missing: the node then reports it stale (the
controller commands zero torque) and the sim advances.

In real time (``supersede=True``) a tick that is still waiting when a later one is complete is
dropped (counted in ``skipped``): its inputs will never come, since each topic arrives in order,
and an output for it would be older than one already sent.

Each input's arrival time (the node's wall clock, passed to :meth:`TickGate.put`) is kept with
it: a stamp says when the sender measured, the arrival when the node got it; a node must not
trust the sender's clock alone for freshness.

Pure Python, no rclpy: the node passes its own wall-clock reading.
"""

from __future__ import annotations

from typing import Any, NamedTuple


class Tick(NamedTuple):
    """One released tick: its stamp, the inputs that came, the ones that did not."""

    stamp: int                      # ns
    inputs: dict[str, Any]
    missing: tuple[str, ...]
    arrived: dict[str, float] = {}  # s, wall-clock arrival of each input (when given)


class TickGate:
    """Per-stamp input collection with a wall-clock timeout; releases ticks in stamp order."""

    def __init__(self, timeout: float, history: int = 1000, supersede: bool = False) -> None:
        """
        Create a gate.

        :param timeout: s of wall time a tick waits for missing inputs before it is released.
        :param history: most pending stamps kept (older ones are dropped).
        :param supersede: drop a waiting tick once a later one is complete (real time).
        """
        if not timeout > 0:
            raise ValueError('timeout must be > 0')
        self.timeout = timeout
        self.history = history
        self.supersede = supersede
        self.last_done = -1                          # stamp of the last released tick
        self._pending: dict[int, dict[str, Any]] = {}
        self._arrived: dict[int, dict[str, float]] = {}
        self._open: dict[int, tuple[frozenset[str], float]] = {}
        self.timed_out = 0                           # ticks released with inputs missing
        self.late = 0                                # inputs dropped: their tick was released
        self.skipped = 0                             # ticks dropped: a later one was complete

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

    def put(self, name: str, stamp: int, value: Any, now: float | None = None) -> bool:
        """
        Store input ``name`` for ``stamp``; False when that tick is already released.

        :param now: wall-clock arrival time (s), handed on in :attr:`Tick.arrived`.
        """
        if stamp <= self.last_done:
            self.late += 1
            return False
        self._pending.setdefault(stamp, {})[name] = value
        if now is not None:
            self._arrived.setdefault(stamp, {})[name] = now
        if len(self._pending) > self.history:
            for old in sorted(self._pending)[:len(self._pending) - self.history]:
                self._pending.pop(old, None)
                self._open.pop(old, None)
                self._arrived.pop(old, None)
        return True

    def pop(self, now: float) -> list[Tick]:
        """Release every complete or timed-out tick, oldest first (a waiting one blocks)."""
        out: list[Tick] = []
        order = sorted(self._open)
        for i, stamp in enumerate(order):
            required, opened = self._open[stamp]
            inputs = self._pending.get(stamp, {})
            missing = tuple(sorted(required - inputs.keys()))
            if missing and now - opened < self.timeout:
                if not (self.supersede and any(self._complete(s) for s in order[i + 1:])):
                    break
                self.skipped += 1
                del self._open[stamp]
                self._pending.pop(stamp, None)
                self._arrived.pop(stamp, None)
                self.last_done = stamp
                continue
            if missing:
                self.timed_out += 1
            del self._open[stamp]
            self._pending.pop(stamp, None)
            self.last_done = stamp
            out.append(Tick(stamp, inputs, missing, self._arrived.pop(stamp, {})))
        for old in [s for s in self._pending if s <= self.last_done]:
            del self._pending[old]
        for old in [s for s in self._arrived if s <= self.last_done]:
            del self._arrived[old]
        return out

    def _complete(self, stamp: int) -> bool:
        required, _ = self._open[stamp]
        return required <= self._pending.get(stamp, {}).keys()

    @property
    def waiting(self) -> int:
        """Ticks opened and not released yet."""
        return len(self._open)
