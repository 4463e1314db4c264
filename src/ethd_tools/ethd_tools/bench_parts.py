"""
Where the headless runner's time goes: its step split into parts, timed by wrappers.

The wrappers are put on the parts' functions for the timed run only (``unittest.mock.patch``):
the runner itself has no hooks, so it costs nothing when not measured. The time of a part is
its own (exclusive): a part called from inside another (the sensor model's counts inside the
estimator, say) is taken out of the outer one. What no part claims is the loop itself
(``loop``: the joint-state links, forward kinematics of the ring, the queues).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
import time
from typing import Any
from unittest import mock

from ethd_bag.schema import StreamColumns, TickColumns
from ethd_controller.controller import Controller
from ethd_controller.local_world import LocalWorld
from ethd_device.ring_sensors import RingSensors
from ethd_estimator.disc_fit import DiscFitter
from ethd_estimator.estimator import FingerEstimator
from ethd_estimator.kalman import FingerKalman
from ethd_sim import headless
from ethd_sim.physics import Physics
from ethd_sim.scenario import Scenario

#: part -> the functions whose time is that part's: (owner, attribute name).
PARTS: dict[str, tuple[tuple[Any, str], ...]] = {
    'physics': ((Physics, 'step'), (Physics, 'finger_in_ring')),
    'sensor_model': ((RingSensors, 'read'),),
    'centre_fit': ((FingerEstimator, 'centre'), (DiscFitter, 'fit')),
    'kalman': ((FingerKalman, 'predict'), (FingerKalman, 'update'),
               (FingerEstimator, 'update')),
    'scene_local_model': ((headless, 'model_for'), (LocalWorld, 'at')),
    'controller': ((Controller, 'step'), (headless, 'control_inputs')),
    'logging': ((TickColumns, 'add'), (StreamColumns, 'add'), (headless, 'finger_fields'),
                (headless, 'controller_fields'), (headless, 'contact_fields'),
                (headless, 'world_fields')),
}


class _Clock:
    """Exclusive time per part: a stack of the parts running, their children's time."""

    def __init__(self) -> None:
        self.own: dict[str, float] = dict.fromkeys(PARTS, 0.0)
        self._children: list[float] = []

    def wrap(self, part: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        """``fn`` timed as ``part``."""
        now = time.perf_counter
        own, children = self.own, self._children

        def timed(*args: Any, **kwargs: Any) -> Any:
            children.append(0.0)
            t0 = now()
            try:
                return fn(*args, **kwargs)
            finally:
                spent = now() - t0
                inner = children.pop()
                own[part] += spent - inner
                if children:
                    children[-1] += spent
        return timed


@contextmanager
def _timed_parts(clock: _Clock) -> Iterator[None]:
    with ExitStack() as stack:
        for part, targets in PARTS.items():
            for owner, name in targets:
                fn = getattr(owner, name)
                stack.enter_context(mock.patch.object(owner, name, clock.wrap(part, fn)))
        yield


def part_times(scn: Scenario, repeats: int = 3) -> dict[str, Any]:
    """
    The headless run of ``scn`` split into parts: seconds per run and the factor of each.

    Each repeat runs once plain (the total, as ``sim_realtime_factor``) and once with the
    wrappers (the split); the fastest of each counts. The wrappers add their own cost (about
    a microsecond a call, some twenty calls a tick): the parts are scaled to the plain total,
    in proportion to what each measured.

    :return: ``parts``: part -> {``s``: seconds per run, ``share``: of the total,
        ``factor``: simulated seconds per second of that part alone}; ``total_s``,
        ``timed_total_s`` (with the wrappers) and the ``sim_realtime_factor``.
    """
    best_plain, best_split, best_timed = float('inf'), None, float('inf')
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        headless.run(scn)
        best_plain = min(best_plain, time.perf_counter() - t0)
        clock = _Clock()
        with _timed_parts(clock):
            t0 = time.perf_counter()
            headless.run(scn)
            timed = time.perf_counter() - t0
        if timed < best_timed:
            best_timed = timed
            best_split = dict(clock.own, loop=max(0.0, timed - sum(clock.own.values())))
    assert best_split is not None
    scale = best_plain / best_timed
    parts = {}
    for part, s in best_split.items():
        s *= scale
        parts[part] = {'s': round(s, 4), 'share': round(s / best_plain, 3),
                       'factor': round(scn.duration / s, 1) if s > 0 else float('inf')}
    return {'parts': parts, 'total_s': round(best_plain, 3),
            'timed_total_s': round(best_timed, 3),
            'sim_realtime_factor': round(scn.duration / best_plain, 1)}
