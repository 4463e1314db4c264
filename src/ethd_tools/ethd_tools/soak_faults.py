"""
The fault soak: faults injected on a schedule into the real-time graph, and what followed.

Per fault: what the controller did, and whether any force was unsafe.

The graph is one of :data:`DEPLOYMENTS` (``ethd soak --faults --deployment NAME``):

- ``estimator-apart`` (default): the benchmark's candidate (composed, EventsExecutor,
  SCHED_FIFO, recorder at nice 5) with the estimator in a process of its own at normal
  priority, so that it alone can be killed;
- ``composed``: the candidate as ``ethd up --realtime`` runs it on 2 cores, the four nodes in
  one process: the estimator faults hit that process, the controller with it (the drive's
  watchdog, the sim's ``torque_timeout``, is then what zeroes the torque);
- ``separate``: a process per node, each at the priority it asks for, recorder at nice 5 (as
  ``ros2 run`` starts them).

The scenario is ``fig12_smooth`` looped (the finger approaches the wall, presses, leaves,
every 4.5 s). Every :data:`CYCLE` s the faults of :data:`FAULTS` come in turn:

- ``estimator killed``: SIGKILL of the process that holds the estimator, restarted 3 s later
  with the same command line (a crashed node);
- ``estimator hung``: SIGSTOP of that process for 2 s, then SIGCONT (a node that stops
  answering);
- ``bad messages``: a second process publishes, at 1 kHz for 2 s, finger estimates holding
  NaN and contacts with a normal of length 5 on the controller's inputs (a second graph, a
  misbehaving tool);
- ``CPU hog``: two busy processes, one per core, for 10 s (a user's compile).

Afterwards the bag is read back and, per fault, from its start to 2 s after its end: the
ticks by controller status, how long after the start the first refused tick came, how long
after the end control was back (100 OK ticks in a row), the ticks with a nonzero torque while
the status was not OK (unsafe: must be 0), the largest force on the finger in the window and
in the fault-free time, and the longest gap between two controller states. The forces on the
finger are the sim's ground truth, every ``ethd/finger_truth`` message of the bag (one per sim
step), not only those of the steps the controller ticked at: while a fault stops the controller
the finger is still pushed, and that is what counts.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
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

from ethd_bag.schema import FINGER_TRUTH, STATUS_NAMES
from ethd_tools.bench_realtime import CANDIDATE, SEPARATE, Config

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


@dataclass(frozen=True)
class Deployment:
    """How the soak's graph runs, and which process the estimator faults hit."""

    config: Config                  # deployment, executor, scheduling, recorder nice
    own: tuple[str, ...] = ()       # composed: executables in a process of their own
    target: str = 'estimator'       # the process (executable) killed and stopped
    note: str = ''                  # said in the report


#: ``ethd soak --faults --deployment NAME``
DEPLOYMENTS = {
    'estimator-apart': Deployment(CANDIDATE, ('estimator',), 'estimator',
                                  'estimator in its own process'),
    'composed': Deployment(CANDIDATE, (), 'composed',
                           'the estimator faults hit the composed process'),
    'separate': Deployment(replace(SEPARATE, recorder_nice=5), (), 'estimator'),
}
DEFAULT_DEPLOYMENT = 'estimator-apart'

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
    process: str = ''   # the process it hit ('' for the bad messages and the hog)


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

    def __init__(self, procs: list[Any], restart: Any, target: str = 'estimator') -> None:
        """
        Inject into ``procs``.

        :param restart: starts a killed process again (its NodeProcess in, the new one out).
        :param target: the name of the process that holds the estimator.
        """
        self.procs, self.restart, self.target = procs, restart, target

    def _estimator(self) -> Any:
        return next(p for p in self.procs if p.name == self.target)

    def run(self, name: str, duration: float) -> FaultEvent:
        """Inject ``name`` for ``duration`` s (blocking); its window."""
        start = time.time()
        hit = ''
        if name == 'estimator killed':
            est = self._estimator()
            hit = est.name
            est.proc.kill()
            est.proc.wait()
            time.sleep(duration)
            self.procs[self.procs.index(est)] = self.restart(est)
        elif name == 'estimator hung':
            est = self._estimator()
            hit = est.name
            os.kill(est.proc.pid, signal.SIGSTOP)
            try:
                time.sleep(duration)
            finally:
                os.kill(est.proc.pid, signal.SIGCONT)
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
        return FaultEvent(name, start, time.time(), hit)


def in_windows(t: np.ndarray, events: list[FaultEvent]) -> np.ndarray:
    """Which of the times ``t`` (s since the epoch) fall in a fault's window (to AFTER)."""
    inside = np.zeros(len(t), bool)
    for ev in events:
        inside |= (t >= ev.start) & (t <= ev.end + AFTER)
    return inside


def peak_force(truth_t: np.ndarray, truth_force: np.ndarray, mask: np.ndarray
               ) -> tuple[float | None, float | None]:
    """The largest finite force of the truth samples in ``mask``, N, and its time; or Nones."""
    f = np.where(mask & np.isfinite(truth_force), truth_force, -np.inf)
    if not len(f) or not np.isfinite(f.max()):
        return None, None
    i = int(np.argmax(f))
    return round(float(f[i]), 2), float(truth_t[i])


def analyse_fault(t: np.ndarray, status: np.ndarray, torque: np.ndarray,
                  truth: tuple[np.ndarray, np.ndarray], ev: FaultEvent,
                  fault_free_force: float | None,
                  reasons: list[str] | None = None) -> dict[str, Any]:
    """
    What the controller did around one fault (times in s since the epoch, one row per tick).

    :param torque: |tau|, the larger joint's, N.m, per tick.
    :param truth: the sim's ground truth, a row per message (one per sim step, ticked or not):
        stamps (s since the epoch) and |contact force on the finger| (N).
    :param fault_free_force: the largest of the fault-free time (N), reported beside.
    :param reasons: the status reason per tick; the four most frequent in the window are
        reported by their first words.
    """
    win = (t >= ev.start) & (t <= ev.end + AFTER)
    res: dict[str, Any] = {'fault': ev.name, 'start_s': ev.start, 'duration_s':
                           round(ev.end - ev.start, 2), 'ticks': int(win.sum())}
    if ev.process:
        res['process'] = ev.process
    truth_t, truth_f = truth
    twin = (truth_t >= ev.start) & (truth_t <= ev.end + AFTER)
    peak, at = peak_force(truth_t, truth_f, twin)
    res['truth_samples'] = int(twin.sum())
    res['max_finger_force_n'] = peak
    res['max_finger_force_after_s'] = None if at is None else round(at - ev.start, 3)
    res['fault_free_max_finger_force_n'] = fault_free_force
    if not win.any():
        return {**res, 'note': 'no controller state recorded in the window'}
    st, tq, tt = status[win], torque[win], t[win]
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
    res['longest_gap_ms'] = round(1e3 * float(np.diff(tt).max()), 1) if len(tt) > 1 else None
    return res


def truth_forces(bag: Path, namespace: str = '') -> tuple[np.ndarray, np.ndarray]:
    """
    Every ``ethd/finger_truth`` message of a bag: stamps (s) and |contact force| (N).

    :raises BagError: an unreadable bag, or one without the truth topic.
    """
    from ethd_bag.bag_read import load_messages
    from ethd_bag.schema import resolve
    from ethd_bag.typestore import typestore
    topic = resolve(FINGER_TRUTH.name, namespace)
    msgs, types = load_messages(bag, [topic])
    store = typestore()
    t = np.empty(len(msgs))
    f = np.empty(len(msgs))
    for i, (_, _, raw) in enumerate(msgs):
        m = store.deserialize_cdr(raw, types[topic])
        t[i] = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
        f[i] = math.hypot(m.contact_force.x, m.contact_force.y)
    order = np.argsort(t, kind='stable')
    return t[order], f[order]


def analyse(bag: Path, events: list[FaultEvent]) -> dict[str, Any]:
    """Per fault: :func:`analyse_fault`; and the whole run's counts."""
    from ethd_bag.bag_read import read_recording
    rec = read_recording(bag)
    c = rec.columns
    t = rec.t0 + c['t']
    status = np.nan_to_num(c['status'], nan=-1).astype(int)
    torque = np.maximum(np.abs(c['tau1']), np.abs(c['tau2']))
    truth_t, truth_f = truth_forces(bag, rec.namespace)
    in_fault = in_windows(t, events)
    free_peak, free_at = peak_force(truth_t, truth_f, ~in_windows(truth_t, events))
    reasons = rec.labels.get('status_reason', [])
    faults = [analyse_fault(t, status, torque, (truth_t, truth_f), ev, free_peak, reasons)
              for ev in events]
    whole = {'ticks': len(t), 'duration_s': round(float(t[-1] - t[0]), 1) if len(t) else 0.0,
             'truth_samples': len(truth_t),
             'unsafe_ticks': int(np.sum((status != 0) & (torque > 0.0))),
             'ok_percent_fault_free': round(100.0 * float(np.mean(status[~in_fault] == 0)), 2)
             if (~in_fault).any() else None,
             'fault_free_max_finger_force_n': free_peak,
             'fault_free_max_finger_force_at_s': None if free_at is None or not len(t)
             else round(free_at - t[0], 3)}
    return {'faults': faults, 'whole_run': whole, 't': t, 'status': status,
            'truth_t': truth_t, 'force': truth_f}


def figure(res: dict[str, Any], events: list[FaultEvent], path: Path) -> None:
    """Contact force and controller status over the soak, the fault windows shaded."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t0 = res['t'][0] if len(res['t']) else 0.0
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(12, 5.5),
                                 gridspec_kw={'height_ratios': [3, 1]})
    a1.plot(res['truth_t'] - t0, res['force'], lw=0.5, color='#1f77b4')
    a1.set_ylabel('force on the finger (N)')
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
            ' max force on the finger (N) | longest gap (ms) | reasons |')
    rows = [head, '|' + '---|' * 9]
    t0 = faults[0]['start_s'] if faults else 0.0
    for f in faults:
        st = ', '.join(f'{k} {v}' for k, v in (f.get('by_status') or {}).items())
        rs = f.get('note') or '; '.join(f'{k} ({v})'
                                        for k, v in (f.get('reasons_seen') or {}).items())
        at = f.get('max_finger_force_after_s')
        peak = f"{f.get('max_finger_force_n')}" + ('' if at is None else f' at +{at:.2f} s')
        hit = f" ({f['process']})" if f.get('process') else ''
        rows.append(f"| {f['fault']}{hit} | {f['start_s'] - t0 + FAULTS[0][1]:.0f} | {st} | "
                    f"{f.get('first_refused_after_ms')} | {f.get('control_back_after_ms')} | "
                    f"{f.get('unsafe_ticks')} | {peak} "
                    f"(fault-free {f.get('fault_free_max_finger_force_n')}) | "
                    f"{f.get('longest_gap_ms')} | {rs} |")
    return '\n'.join(rows)


def restart_env(dep: Deployment, env: dict[str, str]) -> dict[str, str]:
    """The environment :func:`start_graph` gave ``dep``'s target process (its priority)."""
    from ethd_bringup.graph_run import normal_priority
    return normal_priority(env) if dep.target in dep.own else env


def restarter(env: dict[str, str]) -> Any:
    """
    A restart of a killed graph process: its command line again, in ``env``.

    The killed process's log is kept beside, numbered (``composed.1.log``, ...).
    """
    from ethd_bringup.nodes import COMPOSED, GRAPH
    from ethd_bringup.process import start
    packages = {exe: pkg for pkg, exe in (*GRAPH, COMPOSED)}

    def restart(old: Any) -> Any:
        n = 1 + len(list(old.log.parent.glob(f'{old.name}.*.log')))
        old.log.rename(old.log.with_name(f'{old.name}.{n}.log'))
        return start(packages[old.name], old.name, list(old.proc.args[1:]), old.log.parent, env)
    return restart


def soak_faults(minutes: float = 10.0, out: Path | None = None, report: Any = print,
                deployment: str = DEFAULT_DEPLOYMENT) -> dict[str, Any]:
    """
    Run the fault soak; write ``soak_faults.json``, ``soak_faults.md`` and ``soak_faults.png``.

    :param deployment: one of :data:`DEPLOYMENTS`.
    :return: the results (per fault and for the whole run).
    :raises ValueError: an unknown deployment.
    """
    from tqdm import tqdm

    from ethd_bringup.graph_run import prepare, start_graph
    from ethd_bringup.process import stop_all
    from ethd_tools.bench_realtime import _wait_log
    if deployment not in DEPLOYMENTS:
        raise ValueError(f"deployment must be one of {', '.join(DEPLOYMENTS)}, got "
                         f"'{deployment}'")
    dep = DEPLOYMENTS[deployment]
    out = out or Path(tempfile.mkdtemp(prefix='ethd_soak_faults_'))
    duration = minutes * 60.0
    cfg = dep.config
    scn, d = prepare(SCENARIO, out, 'realtime', list(SCENARIO_OVERRIDES),
                     {'ethd_sim': {'exit_when_done': False}}, deployment=cfg.deployment,
                     own=dep.own)
    env = {**os.environ, **cfg.env}
    procs = start_graph(d, 'realtime', env=env, deployment=cfg.deployment,
                        recorder_nice=cfg.recorder_nice, own=dep.own)
    injector = Injector(procs, restarter(restart_env(dep, env)), dep.target)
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
    summary = {'minutes': minutes, 'deployment': deployment,
               'config': cfg.describe() + (f', {dep.note}' if dep.note else ''),
               'faults': res['faults'], 'whole_run': res['whole_run'], 'bag': str(d / 'bag'),
               'figure': str(out / 'soak_faults.png')}
    (out / 'soak_faults.json').write_text(json.dumps(summary, indent=2))
    summary['table'] = table(res['faults'])
    (out / 'soak_faults.md').write_text(summary['table'] + '\n')
    return summary
