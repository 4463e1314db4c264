"""
Real-time benchmark: ``fig12_smooth`` through the graph on the wall clock, measured from its bag.

Prints the controller's achieved rate, its period jitter (p50/p99/max of |period - 1 ms|), the
sensor-to-torque latency (a scan's sampling time to the recorder's reception of the first torque
computed after the estimate that fused it), samples lost per topic (against the nominal rate and
by ``seq`` gaps) and CPU per node (from /proc). Then the same for a bare rclpy 1 kHz timer in one
idle process, the floor any rclpy node on this machine starts from.
"""

from __future__ import annotations

import os
from pathlib import Path
import tempfile
import time
from typing import Any

import numpy as np

NOMINAL = {'/ethd/proximity': 300.0, '/ethd/finger': 1000.0, '/ethd/contact': 1000.0,
           '/ethd/controller_state': 1000.0, '/ethd/joint_torques': 1000.0,
           '/joint_states': 1000.0, '/ethd/finger_truth': 1000.0}


def _cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _pct(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) if len(x) else float('nan')


def analyse(bag: Path) -> dict[str, Any]:
    """Rates, jitter, latency and losses from a real-time bag."""
    from rosbags.highlevel import AnyReader

    from ethd_bag.typestore import typestore
    rx: dict[str, list[int]] = {}
    stamps: dict[str, list[int]] = {}
    seqs: dict[str, list[int]] = {}
    finger: list[tuple[int, int, float]] = []
    with AnyReader([bag], default_typestore=typestore()) as r:
        for c, ts, raw in r.messages():
            if c.topic not in NOMINAL:
                continue
            m = r.deserialize(raw, c.msgtype)
            st = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
            rx.setdefault(c.topic, []).append(ts)
            stamps.setdefault(c.topic, []).append(st)
            if hasattr(m, 'seq'):
                seqs.setdefault(c.topic, []).append(m.seq)
            if c.topic == '/ethd/finger' and m.valid:
                finger.append((ts, st, m.measurement_age))
    out: dict[str, Any] = {}
    ctl = np.array(stamps.get('/ethd/controller_state', []), dtype=np.int64)
    if len(ctl) > 2:
        dur = (ctl[-1] - ctl[0]) * 1e-9
        per = np.diff(ctl) * 1e-9
        err = np.abs(per - 1e-3)
        out['controller_rate_hz'] = (len(ctl) - 1) / dur
        out['period_error_ms'] = {'p50': _pct(err, 50) * 1e3, 'p99': _pct(err, 99) * 1e3,
                                  'max': float(err.max()) * 1e3}
    # sensor-to-torque latency
    tau_stamp = np.array(stamps.get('/ethd/joint_torques', []), dtype=np.int64)
    tau_rx = np.array(rx.get('/ethd/joint_torques', []), dtype=np.int64)
    order = np.argsort(tau_stamp)
    tau_stamp, tau_rx = tau_stamp[order], tau_rx[order]
    lat = []
    seen_scans: set[int] = set()
    for f_rx, f_st, age in finger:
        scan_t = int(round(f_st - age * 1e9))
        if scan_t in seen_scans or not np.isfinite(age):
            continue
        seen_scans.add(scan_t)
        i = np.searchsorted(tau_stamp, f_rx)
        if i < len(tau_stamp):
            lat.append((tau_rx[i] - scan_t) * 1e-9)
    la = np.array(lat)
    out['sensor_to_torque_latency_ms'] = {'p50': _pct(la, 50) * 1e3, 'p99': _pct(la, 99) * 1e3,
                                          'n': len(la)}
    span = (max(max(v) for v in rx.values()) - min(min(v) for v in rx.values())) * 1e-9
    lost = {}
    for topic, rate in NOMINAL.items():
        n = len(rx.get(topic, []))
        s = np.array(seqs.get(topic, []), dtype=np.int64)
        gaps = int(np.sum(np.maximum(np.diff(np.sort(s)) - 1, 0))) if len(s) > 1 else 0
        lost[topic] = {'received': n, 'nominal': int(rate * span), 'seq_gaps': gaps,
                       'achieved_hz': n / span if span > 0 else float('nan')}
    out['per_topic'] = lost
    return out


def timer_floor(seconds: float = 2.0) -> dict[str, float]:
    """A bare 1 kHz rclpy timer in this (idle) process: achieved rate and period error."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('ethd_bench_timer', context=ctx)
    ticks: list[float] = []
    node.create_timer(1e-3, lambda: ticks.append(time.monotonic()))
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.01)
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    per = np.diff(ticks)
    err = np.abs(per - 1e-3)
    return {'rate_hz': (len(ticks) - 1) / (ticks[-1] - ticks[0]),
            'period_error_p50_ms': _pct(err, 50) * 1e3, 'period_error_p99_ms': _pct(err, 99) * 1e3}


def bench_realtime(scenario: str = 'fig12_smooth', composed: bool = False) -> dict[str, Any]:
    """
    Run the real-time graph once and measure it.

    :param composed: the five nodes in one process (``ethd_tools composed``) instead of five.
    """
    from ethd_bringup.graph_run import GraphError, prepare, recorder_args, start_graph
    from ethd_bringup.process import start, stop_all
    out = Path(tempfile.mkdtemp(prefix='ethd_rt_'))
    scn, d = prepare(scenario, out, 'realtime')
    if composed:
        procs = [start('ethd_tools', 'record', recorder_args(d, 'realtime'), d / 'logs'),
                 start('ethd_tools', 'composed',
                       ['--ros-args', '--params-file', str(d / 'params.yaml')], d / 'logs')]
    else:
        procs = start_graph(d, 'realtime')
    sim = procs[-1]
    cpu: dict[str, float] = {}
    try:
        deadline = time.monotonic() + 60 + 3 * scn.duration
        while 'graph connected' not in sim.tail(20):
            if time.monotonic() > deadline or sim.proc.poll() is not None:
                raise GraphError(f'real-time graph did not start: {sim.tail(3)}')
            time.sleep(0.05)
        c0 = {p.name: _cpu_seconds(p.proc.pid) for p in procs}
        w0 = time.monotonic()
        time.sleep(0.8 * scn.duration)  # CPU over most of the run, every process alive
        w1 = time.monotonic()
        cpu = {p.name: 100.0 * (_cpu_seconds(p.proc.pid) - c0[p.name]) / (w1 - w0)
               for p in procs if p.proc.poll() is None}
        while sim.proc.poll() is None and 'done after' not in sim.tail(5):
            if time.monotonic() > deadline:
                raise GraphError('real-time run did not finish')
            time.sleep(0.05)
        time.sleep(0.3)
    finally:
        stop_all(procs)
    res = analyse(d / 'bag')
    res['cpu_percent_per_node'] = cpu
    res['bag'] = str(d / 'bag')
    res['cores'] = os.cpu_count()
    res['processes'] = 'recorder + one process with the five nodes' if composed else \
        'recorder + five node processes'
    res['bare_rclpy_1khz_timer'] = timer_floor()
    return res
