"""Benchmarks: the headless runner (times real time), the recorder's storage, bag reading."""

from __future__ import annotations

from pathlib import Path
import tempfile
import time
from typing import Any
from unittest import mock

from ethd_analysis.metrics import compute_metrics
from ethd_bag.bag_read import load_messages, read_recording
from ethd_bag.bag_split import SplitBagWriter
from ethd_bag.bag_write import write_bag
from ethd_bag.typestore import typestore
from ethd_bringup.graph_run import RECORD_SPLIT
from ethd_controller.controller import Controller
from ethd_device.device import DeviceParams
from ethd_sim.headless import run
from ethd_sim.scenario import PAPER_SCENARIOS, load_scenario
from ethd_tools.bench_parts import part_times


def bench(repeats: int = 3) -> dict[str, Any]:
    """
    Time the simulation alone, bag writing, bag reading + metrics, for one and all scenarios.

    ``headless_parts`` splits the simulation's time into the parts of its step
    (:func:`ethd_tools.bench_parts.part_times`): seconds per run, share, and the factor each
    part alone would allow.

    :return: numbers, in seconds and ratios to real time (best of ``repeats``).
    """
    scn = load_scenario('fig12_smooth')
    sim = min(_timed(lambda: run(scn))[0] for _ in range(repeats))
    log = run(scn)
    with tempfile.TemporaryDirectory() as tmp:
        w, _ = _timed(lambda: write_bag(log, Path(tmp) / 'b', scenario=scn.data))
        r, rec = _timed(lambda: read_recording(Path(tmp) / 'b'))
        m, _ = _timed(lambda: compute_metrics(rec.columns))
        msgs = sum(rec.counts.values())
        raw, types = load_messages(Path(tmp) / 'b')
        rec_rate = {st: _record_rate(raw, types, Path(tmp) / f'rec_{st}', st)
                    for st in ('mcap', 'sqlite3')}
        # as under ethd up: a file every RECORD_SPLIT s of messages (closing one costs)
        rec_split = _record_rate(raw, types, Path(tmp) / 'rec_split', 'mcap', RECORD_SPLIT)
    step_us = controller_step_us(scn, repeats)
    parts = part_times(scn, repeats)
    t0 = time.perf_counter()
    for name in PAPER_SCENARIOS:
        run(load_scenario(name))
    all4 = time.perf_counter() - t0
    return {
        'scenario': 'fig12_smooth', 'simulated_s': scn.duration,
        'sim_only_s': round(sim, 3), 'sim_realtime_factor': round(scn.duration / sim, 1),
        'headless_parts': parts['parts'],
        'headless_parts_timed_overhead': round(parts['timed_total_s'] / parts['total_s'], 2),
        'bag_write_s': round(w, 3), 'bag_read_s': round(r, 3), 'metrics_s': round(m, 3),
        'messages': msgs, 'bag_read_msgs_per_s': round(msgs / r),
        'end_to_end_realtime_factor': round(scn.duration / (sim + w + r + m), 1),
        'all_four_sim_only_s': round(all4, 2),
        'controller_step_us_per_tick': round(step_us, 1),
        'recorder_storage_msgs_per_s': rec_rate,
        f'recorder_storage_msgs_per_s_mcap_split_{RECORD_SPLIT:g}s': rec_split,
    }


def _record_rate(raw: list[tuple[str, int, bytes]], types: dict[str, str], path: Path,
                 storage: str, split: float = 10.0) -> int:
    """
    Messages/s the recorder's split writer stores (what bounds a recorder after DDS).

    :param split: s of messages per file.
    """
    w = SplitBagWriter(path, typestore(), storage, max_duration=split)
    for topic in {t for t, _, _ in raw}:
        w.add_topic(topic, types[topic])
    t0 = time.perf_counter()
    for topic, ts, data in raw:
        w.write(topic, ts, data)
    w.close()
    return round(len(raw) / (time.perf_counter() - t0))


def controller_step_us(scn: Any, repeats: int = 3) -> float:
    """
    CPU time of ``Controller.step`` per tick (µs), on the inputs of one headless run of ``scn``.

    The inputs are captured from the run, then replayed into a fresh controller ``repeats``
    times; the fastest replay counts (thread CPU time: another process's load does not count).
    """
    inputs: list[Any] = []
    step = Controller.step

    def capture(self: Controller, inp: Any) -> Any:
        inputs.append(inp)
        return step(self, inp)

    with mock.patch.object(Controller, 'step', capture):
        run(scn)
    best = float('inf')
    for _ in range(max(1, repeats)):
        ctl = Controller(scn.controller, DeviceParams().geometry)
        t0 = time.thread_time()
        for inp in inputs:
            ctl.step(inp)
        best = min(best, time.thread_time() - t0)
    return 1e6 * best / len(inputs)


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out
