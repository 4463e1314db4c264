"""Benchmark of the headless runner: times faster than real time, per stage."""

from __future__ import annotations

from pathlib import Path
import tempfile
import time
from typing import Any

from ethd_sim.headless import run
from ethd_sim.scenario import PAPER_SCENARIOS, load_scenario
from ethd_tools.bag_read import read_recording
from ethd_tools.bag_write import write_bag
from ethd_tools.metrics import compute_metrics


def bench(repeats: int = 3) -> dict[str, Any]:
    """
    Time the simulation alone, bag writing, bag reading + metrics, for one and all scenarios.

    :return: numbers, in seconds and ratios to real time (best of ``repeats``).
    """
    scn = load_scenario('fig12_smooth')
    sim = min(_timed(lambda: run(scn))[0] for _ in range(repeats))
    log = run(scn)
    with tempfile.TemporaryDirectory() as tmp:
        w, _ = _timed(lambda: write_bag(log, Path(tmp) / 'b'))
        r, rec = _timed(lambda: read_recording(Path(tmp) / 'b'))
        m, _ = _timed(lambda: compute_metrics(rec.columns))
        msgs = sum(rec.counts.values())
    t0 = time.perf_counter()
    for name in PAPER_SCENARIOS:
        run(load_scenario(name))
    all4 = time.perf_counter() - t0
    return {
        'scenario': 'fig12_smooth', 'simulated_s': scn.duration,
        'sim_only_s': round(sim, 3), 'sim_realtime_factor': round(scn.duration / sim, 1),
        'bag_write_s': round(w, 3), 'bag_read_s': round(r, 3), 'metrics_s': round(m, 3),
        'messages': msgs, 'bag_read_msgs_per_s': round(msgs / r),
        'end_to_end_realtime_factor': round(scn.duration / (sim + w + r + m), 1),
        'all_four_sim_only_s': round(all4, 2),
    }


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out
