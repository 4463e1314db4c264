"""
The fault soak: faults injected on a schedule into the real-time graph, and what followed.

Per fault: what the controller did, and whether any force was unsafe.

The graph is the benchmark's candidate (composed, EventsExecutor, SCHED_FIFO, recorder at
nice 5) with the estimator in a process of its own, so that it can be killed; the scenario is
``fig12_smooth`` looped (the finger approaches the wall, presses, leaves, every 4.5 s). Every
:data:`CYCLE` s the faults of :data:`FAULTS` come in turn:

- ``estimator killed``: SIGKILL, restarted 3 s later (a crashed node);
- ``estimator hung``: SIGSTOP for 2 s, then SIGCONT (a node that stops answering);
- ``bad messages``: a second process publishes, at 1 kHz for 2 s, finger estimates holding
  NaN and contacts with a normal of length 5 on the controller's inputs (a second graph, a
  misbehaving tool);
- ``CPU hog``: two busy processes, one per core, for 10 s (a user's compile).

Afterwards the bag is read back and, per fault, from its start to 2 s after its end: the
ticks by controller status, how long after the start the first refused tick came, how long
after the end control was back (100 OK ticks in a row), the ticks with a nonzero torque while
the status was not OK (unsafe: must be 0), the largest contact force on the finger against the
largest of the fault-free time, and the longest gap between two controller states.
"""

from __future__ import annotations

from dataclasses import dataclass
import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time
from typing import Any

import numpy as np

from ethd_bag.schema import STATUS_NAMES

#: the scenario the soak plays, and how: looped, the sim replaying it every ``duration`` s of
#: the scenario (4.5 s), endless (the soak stops it). Setting the soak's length as
#: ``duration`` made the loop one period long: the finger approached the wall once and then
#: held still in free space for the rest of the soak, so no fault met a contact.
SCENARIO = 'fig12_smooth'
SCENARIO_OVERRIDES = ('loop=true',)
#: (name, offset in the cycle (s), duration (s))
FAULTS = (('estimator killed', 20.0, 3.0), ('estimator hung', 45.0, 2.0),
          ('bad messages', 70.0, 2.0), ('CPU hog', 95.0, 10.0))
#: s, one round of every fault
CYCLE = 120.0
#: s after a fault's end still counted as its window
AFTER = 2.0
#: OK ticks in a row that count as control being back
BACK_OK = 100

_BAD_PUBLISHER = """
import math, sys, time
import rclpy
from ethd_msgs.msg import ContactState, FingerState
from ethd_ros.qos import stream_qos
rclpy.init()
node = rclpy.create_node('ethd_fault_injector')
pf = node.create_publisher(FingerState, 'ethd/finger', stream_qos(writer=True))
pc = node.create_publisher(ContactState, 'ethd/contact', stream_qos(writer=True))
end = time.monotonic() + float(sys.argv[1])
while time.monotonic() < end:
    ns = node.get_clock().now().nanoseconds
    f = FingerState(valid=True, measurement_age=0.0, radius=math.nan)
    f.position_base.x = f.position_base.y = math.nan
    c = ContactState(d_finger=-0.01, d_ring=-0.01, d_finger_center=-0.002,
                     d_ring_center=0.002)
    c.normal.x = c.normal_ring.x = 5.0
    for m in (f, c):
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        m.header.frame_id = 'base'
    pf.publish(f)
    pc.publish(c)
    time.sleep(0.001)
node.destroy_node()
rclpy.try_shutdown()
"""
_HOG = 'import time\ne = time.monotonic() + {0}\nwhile time.monotonic() < e:\n    pass\n'


@dataclass
class FaultEvent:
    """One injected fault: its kind and wall-clock window (s since the epoch)."""

    name: str
    start: float
    end: float


def schedule(minutes: float) -> list[tuple[str, float, float]]:
    """The faults of a soak of ``minutes``: (name, offset from the start (s), duration)."""
    total = minutes * 60.0
    out = []
    for k in range(int(math.ceil(total / CYCLE))):
        for name, off, dur in FAULTS:
            t = k * CYCLE + off
            if t + dur + AFTER <= total:
                out.append((name, t, dur))
    return out


class Injector:
    """Injects the faults into a running graph (``procs`` as :func:`start_graph` gave them)."""

    def __init__(self, procs: list[Any], restart: Any) -> None:
        """
        Inject into ``procs``.

        :param restart: starts the estimator again; returns its NodeProcess.
        """
        self.procs, self.restart = procs, restart

    def _estimator(self) -> Any:
        return next(p for p in self.procs if p.name == 'estimator')

    def run(self, name: str, duration: float) -> FaultEvent:
        """Inject ``name`` for ``duration`` s (blocking); its window."""
        start = time.time()
        if name == 'estimator killed':
            est = self._estimator()
            est.proc.kill()
            est.proc.wait()
            time.sleep(duration)
            self.procs[self.procs.index(est)] = self.restart()
        elif name == 'estimator hung':
            pid = self._estimator().proc.pid
            os.kill(pid, signal.SIGSTOP)
            try:
                time.sleep(duration)
            finally:
                os.kill(pid, signal.SIGCONT)
        elif name == 'bad messages':
            subprocess.run([sys.executable, '-c', _BAD_PUBLISHER, str(duration)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           timeout=duration + 60)
        elif name == 'CPU hog':
            hogs: list[subprocess.Popen] = []
            try:  # a stop signal meanwhile ends them too
                for _ in range(os.cpu_count() or 2):
                    hogs.append(subprocess.Popen([sys.executable, '-c', _HOG.format(duration)]))
                for h in hogs:
                    h.wait(timeout=duration + 30)
            finally:
                for h in hogs:
                    if h.poll() is None:
                        h.kill()
                        h.wait()
        else:
            raise ValueError(f'unknown fault {name!r}')
        return FaultEvent(name, start, time.time())


def analyse_fault(t: np.ndarray, status: np.ndarray, torque: np.ndarray, force: np.ndarray,
                  ev: FaultEvent, baseline_force: float,
                  reasons: list[str] | None = None) -> dict[str, Any]:
    """
    What the controller did around one fault (times in s since the epoch, one row per tick).

    :param torque: |tau|, the larger joint's, N.m, per tick.
    :param force: |contact force on the finger|, N, per tick (NaN: no truth sample).
    :param reasons: the status reason per tick; the four most frequent in the window are
        reported by their first words.
    """
    win = (t >= ev.start) & (t <= ev.end + AFTER)
    res: dict[str, Any] = {'fault': ev.name, 'start_s': ev.start, 'duration_s':
                           round(ev.end - ev.start, 2), 'ticks': int(win.sum())}
    if not win.any():
        return {**res, 'note': 'no controller state recorded in the window'}
    st, tq, fc, tt = status[win], torque[win], force[win], t[win]
    res['by_status'] = {STATUS_NAMES.get(int(k), str(k)): int(n)
                        for k, n in zip(*np.unique(st, return_counts=True))}
    bad = np.flatnonzero(st != 0)
    res['first_refused_after_ms'] = round(1e3 * (tt[bad[0]] - ev.start), 1) if len(bad) \
        else None
    seen: dict[str, int] = {}
    for i in np.flatnonzero(win):
        if reasons is not None and i < len(reasons) and reasons[i]:
            key = reasons[i].split(':')[0]
            seen[key] = seen.get(key, 0) + 1
    res['reasons_seen'] = dict(sorted(seen.items(), key=lambda kv: -kv[1])[:4])
    after = np.flatnonzero(tt >= ev.end)
    back = None
    run = 0
    for i in after:
        run = run + 1 if st[i] == 0 else 0
        if run >= BACK_OK:
            back = round(1e3 * (tt[i - BACK_OK + 1] - ev.end), 1)
            break
    res['control_back_after_ms'] = back
    res['unsafe_ticks'] = int(np.sum((st != 0) & (tq > 0.0)))
    res['max_torque_nm'] = round(float(tq.max()), 3)
    f = fc[np.isfinite(fc)]
    res['max_contact_force_n'] = round(float(f.max()), 2) if len(f) else None
    res['fault_free_max_contact_force_n'] = round(baseline_force, 2)
    res['longest_gap_ms'] = round(1e3 * float(np.diff(tt).max()), 1) if len(tt) > 1 else None
    return res


def analyse(bag: Path, events: list[FaultEvent]) -> dict[str, Any]:
    """Per fault: :func:`analyse_fault`; and the whole run's counts."""
    from ethd_bag.bag_read import read_recording
    rec = read_recording(bag)
    c = rec.columns
    t = rec.t0 + c['t']
    status = np.nan_to_num(c['status'], nan=-1).astype(int)
    torque = np.maximum(np.abs(c['tau1']), np.abs(c['tau2']))
    force = np.hypot(c['fc_x'], c['fc_y'])
    in_fault = np.zeros(len(t), bool)
    for ev in events:
        in_fault |= (t >= ev.start) & (t <= ev.end + AFTER)
    free = ~in_fault & np.isfinite(force)
    base = float(force[free].max()) if free.any() else math.nan
    reasons = rec.labels.get('status_reason', [])
    faults = [analyse_fault(t, status, torque, force, ev, base, reasons) for ev in events]
    whole = {'ticks': len(t), 'duration_s': round(float(t[-1] - t[0]), 1) if len(t) else 0.0,
             'unsafe_ticks': int(np.sum((status != 0) & (torque > 0.0))),
             'ok_percent_fault_free': round(100.0 * float(np.mean(status[~in_fault] == 0)), 2)
             if (~in_fault).any() else None,
             'fault_free_max_contact_force_n': round(base, 2)}
    return {'faults': faults, 'whole_run': whole, 't': t, 'status': status, 'force': force}


def figure(res: dict[str, Any], events: list[FaultEvent], path: Path) -> None:
    """Contact force and controller status over the soak, the fault windows shaded."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t0 = res['t'][0] if len(res['t']) else 0.0
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(12, 5.5),
                                 gridspec_kw={'height_ratios': [3, 1]})
    a1.plot(res['t'] - t0, res['force'], lw=0.5, color='#1f77b4')
    a1.set_ylabel('contact force on the finger (N)')
    a2.plot(res['t'] - t0, res['status'], lw=0.6, color='#d62728', drawstyle='steps-post')
    a2.set_yticks(list(STATUS_NAMES), list(STATUS_NAMES.values()))
    a2.set_xlabel('time (s)')
    colors = {'estimator killed': '#ff7f0e', 'estimator hung': '#9467bd',
              'bad messages': '#8c564b', 'CPU hog': '#7f7f7f'}
    for ev in events:
        for ax in (a1, a2):
            ax.axvspan(ev.start - t0, ev.end + AFTER - t0, color=colors.get(ev.name, '#ccc'),
                       alpha=0.25, lw=0)
        a1.text(ev.start - t0, a1.get_ylim()[1] * 0.95, ev.name, fontsize=7, rotation=90,
                va='top')
    a1.set_title('fault soak: fig12_smooth looped in real time, faults shaded')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table(faults: list[dict[str, Any]]) -> str:
    """The per-fault results as a markdown table."""
    head = ('| fault | t (s) | ticks by status | first refused (ms) | back (ms) | unsafe ticks |'
            ' max contact force (N) | longest gap (ms) | reasons |')
    rows = [head, '|' + '---|' * 9]
    t0 = faults[0]['start_s'] if faults else 0.0
    for f in faults:
        st = ', '.join(f'{k} {v}' for k, v in (f.get('by_status') or {}).items())
        rs = '; '.join(f'{k} ({v})' for k, v in (f.get('reasons_seen') or {}).items())
        rows.append(f"| {f['fault']} | {f['start_s'] - t0 + FAULTS[0][1]:.0f} | {st} | "
                    f"{f.get('first_refused_after_ms')} | {f.get('control_back_after_ms')} | "
                    f"{f.get('unsafe_ticks')} | {f.get('max_contact_force_n')} "
                    f"(fault-free {f.get('fault_free_max_contact_force_n')}) | "
                    f"{f.get('longest_gap_ms')} | {rs} |")
    return '\n'.join(rows)


def soak_faults(minutes: float = 10.0, out: Path | None = None,
                report: Any = print) -> dict[str, Any]:
    """
    Run the fault soak; write ``soak_faults.json``, ``soak_faults.md`` and ``soak_faults.png``.

    :return: the results (per fault and for the whole run).
    """
    from tqdm import tqdm

    from ethd_bringup.graph_run import normal_priority, prepare, ros_args, start_graph
    from ethd_bringup.process import start, stop_all
    from ethd_tools.bench_realtime import CANDIDATE, _wait_log
    out = out or Path(tempfile.mkdtemp(prefix='ethd_soak_faults_'))
    duration = minutes * 60.0
    cfg = CANDIDATE
    own = ('estimator',)
    scn, d = prepare(SCENARIO, out, 'realtime', list(SCENARIO_OVERRIDES),
                     {'ethd_sim': {'exit_when_done': False}}, deployment=cfg.deployment,
                     own=own)
    env = {**os.environ, **cfg.env}
    procs = start_graph(d, 'realtime', env=env, deployment=cfg.deployment,
                        recorder_nice=cfg.recorder_nice, own=own)
    args = [*ros_args(''), '--params-file', str(d / 'params.yaml')]
    own_env = normal_priority(env)  # as start_graph started it
    injector = Injector(procs, lambda: start('ethd_estimator', 'estimator', args,
                                             d / 'logs', own_env))
    sim = procs[-1]
    plan = schedule(minutes)
    events: list[FaultEvent] = []
    try:
        _wait_log(sim, 'graph connected', time.monotonic() + 90, 'real-time graph did not start')
        t_start = time.monotonic()
        with tqdm(total=duration, unit='s', desc='fault soak', mininterval=1.0,
                  bar_format='{l_bar}{bar}| {n:.0f}/{total:.0f} s [{elapsed}<{remaining}]'
                  ) as bar:
            for name, off, dur in plan:
                while time.monotonic() - t_start < off:
                    time.sleep(0.2)
                    bar.update(min(time.monotonic() - t_start, duration) - bar.n)
                ev = injector.run(name, dur)
                events.append(ev)
                bar.write(f'{time.monotonic() - t_start:6.1f} s: {name} ({dur:g} s)')
            while time.monotonic() - t_start < duration:
                time.sleep(0.5)
                bar.update(min(time.monotonic() - t_start, duration) - bar.n)
                if sim.proc.poll() is not None:
                    raise RuntimeError(f'the sim stopped: {sim.tail(3)}')
    finally:
        stop_all(procs)
    report('reading the bag back ...')
    res = analyse(d / 'bag', events)
    figure(res, events, out / 'soak_faults.png')
    summary = {'minutes': minutes, 'config': cfg.describe() + ', estimator in its own process',
               'faults': res['faults'], 'whole_run': res['whole_run'], 'bag': str(d / 'bag'),
               'figure': str(out / 'soak_faults.png')}
    (out / 'soak_faults.json').write_text(json.dumps(summary, indent=2))
    summary['table'] = table(res['faults'])
    (out / 'soak_faults.md').write_text(summary['table'] + '\n')
    return summary
