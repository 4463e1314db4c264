"""
Real-time benchmark: ``fig12_smooth`` on the wall clock through the graph, measured from its bag.

Each configuration (deployment, executor, scheduling) runs the same scenario for ``duration``
s with the recorder recording every topic, then stays up idle for a few seconds. Measured:

- from the bag (:mod:`ethd_analysis.realtime`): controller ticks per second, period error,
  fresh ticks, scan -> torque latency (recorder reception), topic rates and ``seq`` gaps;
- from the sim's own log: the torque latency the drive sees (sample stamp -> torque arrival);
- from /proc: CPU of every process while the loop runs (also per 1 kHz tick, in us) and while
  the graph is idle, and resident memory.

The baseline is the first design measured in the same run (a process per node, rclpy's
SingleThreadedExecutor, normal priority); ratios are candidate / baseline.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import os
from pathlib import Path
import re
import tempfile
import time
from typing import Any

from ethd_analysis.realtime import analyse_timing, read_timing

IDLE_S = 3.0  # s of idle graph measured after the scenario


@dataclass(frozen=True)
class Config:
    """One way of running the real-time graph."""

    name: str
    deployment: str                 # 'separate' or 'composed'
    executor: str = 'events'        # ETHD_EXECUTOR
    #: ETHD_RT_PRIORITY (SCHED_FIFO; 0: normal; None: unset, the nodes' own: the sim and the
    #: controller ask for ethd_ros.node_main.LOOP_PRIORITY in real time)
    priority: int | None = None
    recorder_nice: int = 0
    local_bus: bool = True

    @property
    def env(self) -> dict[str, str]:
        """The environment variables of the processes."""
        env = {'ETHD_EXECUTOR': self.executor}
        if self.priority is not None:
            env['ETHD_RT_PRIORITY'] = str(self.priority)
        return env

    def describe(self) -> str:
        """One line."""
        return (f'{self.deployment}, {self.executor} executor'
                + (f', SCHED_FIFO {self.priority}' if self.priority else
                   ', normal priority' if self.priority == 0 else ', SCHED_FIFO as the nodes '
                   'ask (sim, controller 20; sensing 10)')
                + ('' if self.local_bus or self.deployment != 'composed' else ', no local bus')
                + (f', recorder nice {self.recorder_nice}' if self.recorder_nice else ''))


#: The first design: a process per node, rclpy's default executor, normal priority.
BASELINE = Config('baseline', 'separate', executor='single', priority=0)
#: What ``ethd up --realtime`` does on this machine (2 cores: composed).
CANDIDATE = Config('candidate', 'composed', priority=20, recorder_nice=5)
#: The five nodes as ``ros2 run`` starts them: a process each (each asks for its SCHED_FIFO
#: priority itself in real time: the sim and the controller 20, the sensing chain 10).
SEPARATE = Config('separate', 'separate')
#: One lever at a time, from the baseline to the candidate (``ethd bench --realtime --levers``).
LEVERS = (
    BASELINE,
    Config('events', 'separate', priority=0),
    Config('composed_dds', 'composed', priority=0, local_bus=False),
    Config('composed', 'composed', priority=0),
    Config('composed_fifo', 'composed', priority=20),
    CANDIDATE,
)


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process (its threads included), s."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def rss_mb(pid: int) -> float:
    """Resident memory of a process, MB."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024
    return math.nan


_LATENCY = re.compile(r'torque latency over the run: n (\d+), p50 ([\d.]+) ms, p99 ([\d.]+) ms, '
                      r'max ([\d.]+) ms; (\d+) periods lost')


def sim_latency(log_text: str) -> dict[str, float]:
    """The sim's own latency summary (last run in the log), or {} when absent."""
    found = _LATENCY.findall(log_text)
    if not found:
        return {}
    n, p50, p99, mx, lost = found[-1]
    return {'n': int(n), 'p50': float(p50), 'p99': float(p99), 'max': float(mx),
            'periods_lost': int(lost)}


def _wait_log(proc: Any, text: str, deadline: float, what: str) -> None:
    from ethd_bringup.graph_run import GraphError
    while text not in proc.tail(40):
        if time.monotonic() > deadline or proc.proc.poll() is not None:
            raise GraphError(f'{what}: {proc.tail(3)}')
        time.sleep(0.02)


def run_config(cfg: Config, duration: float, out: Path, progress: Any = None
               ) -> dict[str, Any]:
    """
    Run the real-time graph once in ``cfg`` and measure it.

    :param progress: a tqdm bar advanced by the simulated seconds.
    """
    from ethd_bringup.graph_run import prepare, start_graph
    from ethd_bringup.process import stop_all
    scn, d = prepare('fig12_smooth', out / cfg.name, 'realtime', [f'duration={duration}'],
                     {'ethd_sim': {'exit_when_done': False}}, deployment=cfg.deployment)
    env = {**os.environ, **cfg.env}
    procs = start_graph(d, 'realtime', env=env, deployment=cfg.deployment,
                        recorder_nice=cfg.recorder_nice, local_bus=cfg.local_bus)
    sim = procs[-1]
    res: dict[str, Any] = {'config': cfg.describe()}
    try:
        deadline = time.monotonic() + 90 + 2 * scn.duration
        _wait_log(sim, 'graph connected', deadline, 'real-time graph did not start')
        time.sleep(0.5)
        c0 = {p.name: cpu_seconds(p.proc.pid) for p in procs}
        w0 = time.monotonic()
        done = 0.0
        while 'done after' not in sim.tail(8):
            if time.monotonic() > deadline or sim.proc.poll() is not None:
                raise TimeoutError(f'real-time run did not finish: {sim.tail(3)}')
            time.sleep(0.1)
            if progress is not None:
                now = min(time.monotonic() - w0, scn.duration)
                progress.update(now - done)
                done = now
        w1 = time.monotonic()
        c1 = {p.name: cpu_seconds(p.proc.pid) for p in procs}
        time.sleep(0.5)  # the last messages; then the graph is idle (the sim stays up)
        c2 = {p.name: cpu_seconds(p.proc.pid) for p in procs}
        time.sleep(IDLE_S)
        c3 = {p.name: cpu_seconds(p.proc.pid) for p in procs}
        res['rss_mb'] = {p.name: round(rss_mb(p.proc.pid), 1) for p in procs}
        if progress is not None:
            progress.update(scn.duration - done)
    finally:
        stop_all(procs)
    cpu = {n: 100.0 * (c1[n] - c0[n]) / (w1 - w0) for n in c0}
    res['cpu_percent'] = {n: round(v, 1) for n, v in cpu.items()}
    res['cpu_percent_total'] = round(sum(cpu.values()), 1)
    res['cpu_us_per_tick'] = {n: round(v / 100 * 1e6 / 1000.0, 1) for n, v in cpu.items()}
    idle = {n: 100.0 * (c3[n] - c2[n]) / IDLE_S for n in c2}
    res['idle_cpu_percent'] = {n: round(v, 1) for n, v in idle.items()}
    res['idle_cpu_percent_total'] = round(sum(idle.values()), 1)
    res['sim_torque_latency_ms'] = sim_latency(sim.log.read_text(errors='replace'))
    res.update(analyse_timing(read_timing(d / 'bag'), window=(0.0, scn.duration)))
    res['bag'] = str(d / 'bag')
    return res


def lockstep_speed(deployment: str, out: Path) -> dict[str, float]:
    """Wall time of fig12_smooth in lockstep (from the sim's start to its end) and per sim s."""
    from ethd_bringup.graph_run import prepare, start_graph
    from ethd_bringup.process import stop_all
    scn, d = prepare('fig12_smooth', out / f'lockstep_{deployment}', 'lockstep',
                     deployment=deployment)
    procs = start_graph(d, 'lockstep', deployment=deployment)
    sim = procs[-1]
    try:
        deadline = time.monotonic() + 120 + 40 * scn.duration
        _wait_log(sim, 'graph connected', deadline, 'lockstep graph did not start')
        t0 = time.monotonic()
        while sim.proc.poll() is None:
            if time.monotonic() > deadline:
                raise TimeoutError('lockstep run did not finish')
            time.sleep(0.02)
        wall = time.monotonic() - t0
    finally:
        stop_all(procs)
    return {'wall_s': round(wall, 2), 'realtime_factor': round(scn.duration / wall, 2)}


ROWS = (
    ('controller ticks per second', lambda r: r.get('controller_rate_hz'), '{:.0f}'),
    ('period error p50 / p99 / max (ms)', lambda r: _three(r.get('period_error_ms')), '{}'),
    ('receive-time period error p50 / p99 / max (ms)',
     lambda r: _three(r.get('receive_period_error_ms')), '{}'),
    ('fresh ticks while the scenario runs (%)', lambda r: r.get('fresh_ticks_percent'),
     '{:.2f}'),
    ('torque latency at the sim p50 / p99 / max (ms)',
     lambda r: _three(r.get('sim_torque_latency_ms')), '{}'),
    ('scan -> torque latency, recorder receptions p50 / p99 / max (ms)',
     lambda r: _three(r.get('sensor_to_torque_latency_ms')), '{}'),
    ('joint_states / proximity rates (Hz)', lambda r: '{:.0f} / {:.0f}'.format(
        r['per_topic']['joint_states']['achieved_hz'],
        r['per_topic']['ethd/proximity']['achieved_hz']) if 'per_topic' in r else None, '{}'),
    ('messages the recorder missed (seq gaps)', lambda r: sum(
        t['seq_gaps'] for t in r['per_topic'].values()) if 'per_topic' in r else None, '{}'),
    ('CPU while running, all processes (% of a core)', lambda r: r.get('cpu_percent_total'),
     '{:.0f}'),
    ('CPU of the idle graph (% of a core)', lambda r: r.get('idle_cpu_percent_total'),
     '{:.1f}'),
)


def _three(d: dict[str, float] | None) -> str | None:
    if not d:
        return None
    return ' / '.join(f'{d[k]:.2f}' for k in ('p50', 'p99', 'max'))


def table(results: dict[str, dict[str, Any]]) -> str:
    """Markdown: one row per figure, one column per configuration."""
    names = list(results)
    lines = ['| | ' + ' | '.join(f'{n} ({results[n].get("config", "")})' for n in names)
             + ' |', '|---|' + '---|' * len(names)]
    for label, get, fmt in ROWS:
        cells = []
        for n in names:
            try:
                v = get(results[n])
            except (KeyError, TypeError):
                v = None
            cells.append('-' if v is None else fmt.format(v))
        lines.append(f'| {label} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def bench_realtime(duration: float = 30.0, levers: bool = False,
                   lockstep: bool = True, out: Path | None = None) -> dict[str, Any]:
    """
    Measure the baseline, the separate deployment and the candidate (or every lever).

    All in one run, one after the other, on the same machine.

    :return: per configuration its figures; 'ratios' (candidate / baseline) of the main ones;
        'lockstep' speeds; 'table' (Markdown).
    """
    from tqdm import tqdm
    out = out or Path(tempfile.mkdtemp(prefix='ethd_bench_rt_'))
    configs = LEVERS if levers else (BASELINE, SEPARATE, CANDIDATE)
    results: dict[str, Any] = {}
    with tqdm(total=duration * len(configs), unit='sim s', desc='real-time runs',
              bar_format='{l_bar}{bar}| {n:.0f}/{total:.0f} sim s [{elapsed}<{remaining}]'
              ) as bar:
        for cfg in configs:
            bar.set_postfix_str(cfg.name)
            results[cfg.name] = run_config(cfg, duration, out, bar)
    base, cand = results[BASELINE.name], results[configs[-1].name]
    ratios = {}
    for key in ('controller_rate_hz', 'fresh_ticks_percent', 'cpu_percent_total',
                'idle_cpu_percent_total'):
        if base.get(key) and cand.get(key) is not None:
            ratios[key] = round(cand[key] / base[key], 2)
    report: dict[str, Any] = {'cores': os.cpu_count(), 'duration_s': duration,
                              'configs': results, 'ratios_candidate_to_baseline': ratios}
    if lockstep:
        report['lockstep'] = {dep: lockstep_speed(dep, out) for dep in ('separate',
                                                                        'composed')}
    report['table'] = table(results)
    return report


def soak(minutes: float = 10.0, out: Path | None = None, cfg: Config = CANDIDATE,
         report: Any = print) -> dict[str, Any]:
    """
    Run the real-time graph for ``minutes`` and report it minute by minute.

    Every minute, live: CPU and memory per process; at the end every figure of :data:`ROWS`
    per minute, from the bag, and the memory growth.

    :param report: called with each line of the live report.
    """
    from tqdm import tqdm

    from ethd_bringup.graph_run import prepare, start_graph
    from ethd_bringup.process import stop_all
    out = out or Path(tempfile.mkdtemp(prefix='ethd_soak_'))
    duration = minutes * 60.0
    scn, d = prepare('fig12_smooth', out, 'realtime', [f'duration={duration}'],
                     {'ethd_sim': {'exit_when_done': False}}, deployment=cfg.deployment)
    procs = start_graph(d, 'realtime', env={**os.environ, **cfg.env},
                        deployment=cfg.deployment, recorder_nice=cfg.recorder_nice)
    sim = procs[-1]
    live: list[dict[str, Any]] = []
    try:
        deadline = time.monotonic() + 90 + 2 * duration
        _wait_log(sim, 'graph connected', deadline, 'real-time graph did not start')
        t_start = time.monotonic()
        c_prev = {p.name: cpu_seconds(p.proc.pid) for p in procs}
        w_prev = t_start
        with tqdm(total=duration, unit='s', desc='soak', mininterval=1.0,
                  bar_format='{l_bar}{bar}| {n:.0f}/{total:.0f} s [{elapsed}<{remaining}]'
                  ) as bar:
            minute = 1
            while 'done after' not in sim.tail(8):
                if time.monotonic() > deadline or any(p.proc.poll() is not None
                                                      for p in procs):
                    raise TimeoutError(f'soak stopped: {sim.tail(3)}')
                time.sleep(0.5)
                now = time.monotonic()
                bar.update(min(now - t_start, duration) - bar.n)
                if now - t_start >= 60.0 * minute:
                    c = {p.name: cpu_seconds(p.proc.pid) for p in procs}
                    row = {'minute': minute,
                           'cpu_percent': {n: round(100 * (c[n] - c_prev[n]) / (now - w_prev),
                                                    1) for n in c},
                           'rss_mb': {p.name: round(rss_mb(p.proc.pid), 1) for p in procs}}
                    live.append(row)
                    bar.write(f"minute {minute}: CPU % {row['cpu_percent']}, RSS MB "
                              f"{row['rss_mb']}")
                    c_prev, w_prev, minute = c, now, minute + 1
        time.sleep(0.5)
    finally:
        stop_all(procs)
    report('reading the bag back (a few minutes for a 10-minute run) ...')
    data = read_timing(d / 'bag')
    per_minute = []
    t0 = min(int(v['stamp'].min()) for v in data.values() if len(v['stamp']))
    for m in range(int(math.ceil(duration / 60.0))):
        lo, hi = t0 + int(m * 60e9), t0 + int((m + 1) * 60e9)
        part = {t: {k: (a[(v['stamp'] >= lo) & (v['stamp'] < hi)] if len(a) == len(v['stamp'])
                        else a) for k, a in v.items()} for t, v in data.items()}
        r = analyse_timing(part)
        r['minute'] = m + 1
        if m < len(live):
            r['cpu_percent_total'] = round(sum(live[m]['cpu_percent'].values()), 1)
        per_minute.append(r)
    rss0 = live[0]['rss_mb'] if live else {}
    rss1 = live[-1]['rss_mb'] if live else {}
    res = {'config': cfg.describe(), 'minutes': minutes, 'live': live,
           'per_minute': per_minute,
           'rss_growth_mb': {n: round(rss1[n] - rss0[n], 1) for n in rss0 if n in rss1},
           'sim_torque_latency_ms': sim_latency(sim.log.read_text(errors='replace')),
           'whole_run': analyse_timing(data, window=(0.0, duration)), 'bag': str(d / 'bag')}
    res['table'] = table({f"min {r['minute']}": r for r in per_minute}
                         | {'whole run': {**res['whole_run'],
                                          'sim_torque_latency_ms': res['sim_torque_latency_ms']}})
    return res
