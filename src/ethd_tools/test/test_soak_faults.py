"""The fault soak's schedule, per-fault analysis (hand-made series), deployments and options."""

from __future__ import annotations

from pathlib import Path
import subprocess
import sys

import numpy as np

from ethd_tools.soak_faults import (
    AFTER,
    BACK_OK,
    CYCLE,
    DEFAULT_DEPLOYMENT,
    DEPLOYMENTS,
    FAULTS,
    SCENARIO,
    SCENARIO_OVERRIDES,
    FaultEvent,
    Injector,
    analyse_fault,
    restart_env,
    schedule,
    table,
    truth_forces,
)

ROOT = Path(__file__).resolve().parents[3]


def test_schedule_repeats_every_fault_each_cycle_and_fits_the_run():
    plan = schedule(10.0)
    assert len(plan) == 5 * len(FAULTS)
    assert [p[0] for p in plan[:len(FAULTS)]] == [f[0] for f in FAULTS]
    assert plan[len(FAULTS)][1] == CYCLE + FAULTS[0][1]
    assert all(off + dur + AFTER <= 600.0 for _, off, dur in plan)
    assert [p[0] for p in schedule(1.0)] == ['estimator killed', 'estimator hung']


def _ticks(n=10_000, t0=1000.0):
    """Controller ticks (t, status, |tau|) and the truth (a sample per step: t, |F| = 2 N)."""
    t = t0 + 0.001 * np.arange(n)
    return t, np.zeros(n, int), np.full(n, 0.5), (t.copy(), np.full(n, 2.0))


def test_a_fault_handled_safely():
    t, st, tq, truth = _ticks()
    ev = FaultEvent('estimator hung', 1002.0, 1004.0, 'estimator')
    bad = (t >= 1002.05) & (t < 1004.3)
    st[bad], tq[bad] = 1, 0.0
    r = analyse_fault(t, st, tq, truth, ev, fault_free_force=2.0)
    assert r['by_status']['STALE'] == 2250 and 1700 < r['by_status']['OK'] < 1800
    assert abs(r['first_refused_after_ms'] - 50.0) < 1.5
    assert abs(r['control_back_after_ms'] - 300.0) < 1.5
    assert r['unsafe_ticks'] == 0 and r['max_finger_force_n'] == 2.0
    assert r['longest_gap_ms'] == 1.0 and r['process'] == 'estimator'
    assert r['truth_samples'] == 4001 and r['fault_free_max_finger_force_n'] == 2.0


def test_the_force_on_the_finger_comes_from_every_truth_sample_not_only_the_ticks():
    t, st, tq, (tt, tf) = _ticks()
    ev = FaultEvent('estimator killed', 1002.0, 1005.0, 'composed')
    ticked = (t < 1002.5) | (t > 1005.0)     # the controller's process is dead: no ticks
    tf[(tt > 1003.0) & (tt < 1003.01)] = 31.5  # the finger pushed meanwhile
    r = analyse_fault(t[ticked], st[ticked], tq[ticked], (tt, tf), ev, fault_free_force=4.4)
    assert r['max_finger_force_n'] == 31.5 and abs(r['max_finger_force_after_s'] - 1.001) < 1e-6
    assert r['fault_free_max_finger_force_n'] == 4.4 and r['longest_gap_ms'] > 2000.0
    gone = analyse_fault(t[:10], st[:10], tq[:10], (tt, tf), ev, 4.4)  # no tick in the window
    assert 'no controller state' in gone['note'] and gone['max_finger_force_n'] == 31.5
    assert '| estimator killed (composed) |' in table([r]) and '31.5 at +1.00 s' in table([r])


def test_truth_forces_reads_every_truth_message_of_a_bag():
    from ethd_bag.bag_read import read_recording
    bag = ROOT / 'bags' / 'fig12_smooth' / 'bag'
    t, f = truth_forces(bag)
    c = read_recording(bag).columns   # lockstep: one truth message per tick
    assert len(t) == len(c['t']) == 4501 and np.all(np.diff(t) > 0)
    assert np.array_equal(f, np.hypot(c['fc_x'], c['fc_y']))


def test_torque_while_refused_is_counted_unsafe_and_a_flapping_recovery_is_not_back():
    t, st, tq, fc = _ticks()
    ev = FaultEvent('CPU hog', 1001.0, 1003.0)
    st[(t >= 1001.5) & (t < 1001.6)] = 3     # refused, but 0.5 N.m commanded: unsafe
    flap = np.flatnonzero(t >= 1003.0)[: 5 * BACK_OK]
    st[flap[::BACK_OK // 2]] = 1             # never 100 OK ticks in a row for a while
    tq[flap[::BACK_OK // 2]] = 0.0           # (zero torque there: safe)
    r = analyse_fault(t, st, tq, fc, ev, fault_free_force=2.0)
    assert r['unsafe_ticks'] == 100
    assert r['control_back_after_ms'] > 200.0


def test_no_state_in_the_window_says_so():
    t, st, tq, fc = _ticks(100)
    r = analyse_fault(t, st, tq, fc, FaultEvent('CPU hog', 2000.0, 2001.0), 2.0)
    assert r['ticks'] == 0 and 'no controller state' in r['note']
    assert r['truth_samples'] == 0 and r['max_finger_force_n'] is None
    assert 'no controller state' in table([r]).splitlines()[-1]


def test_the_soak_presses_the_wall_every_cycle_of_the_scenario():
    from ethd_sim.scenario import load_scenario
    from ethd_sim.trajectory import LoopedTrajectory
    scn = load_scenario(SCENARIO, list(SCENARIO_OVERRIDES))
    assert scn.loop and scn.duration < 10.0
    looped = LoopedTrajectory(scn.trajectory, scn.duration)
    deepest = max(scn.trajectory.at(0.01 * k)[0] for k in range(int(scn.duration * 100)))
    for cycle in (1, 20, 50):   # minutes into a soak, the target still reaches the wall
        t0 = cycle * scn.duration
        assert max(looped.at(t0 + 0.01 * k)[0]
                   for k in range(int(scn.duration * 100))) == deepest


def test_every_deployment_names_a_process_the_graph_starts_and_its_priority():
    from ethd_bringup.nodes import GRAPH, resolve_deployment
    from ethd_ros.node_main import PRIORITY_ENV
    assert DEFAULT_DEPLOYMENT == 'estimator-apart'
    for name, dep in DEPLOYMENTS.items():
        how = resolve_deployment(dep.config.deployment)
        started = (['composed', *dep.own] if how == 'composed' else [e for _, e in GRAPH])
        assert dep.target in started, name
    fifo = {PRIORITY_ENV: '20', 'X': '1'}
    # a node of its own: normal priority, over the environment and the node's own default
    assert restart_env(DEPLOYMENTS['estimator-apart'], fifo) == {PRIORITY_ENV: '0', 'X': '1'}
    assert restart_env(DEPLOYMENTS['composed'], fifo) == fifo  # the loop's process: FIFO again
    # as ros2 run starts it: no priority set, every node asks for its own (FIFO 20 or 10)
    assert DEPLOYMENTS['separate'].config.priority is None


class _Proc:
    def __init__(self, name):
        self.name = name
        self.proc = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)'])


def test_the_injector_kills_stops_and_restarts_the_deployments_target():
    procs = [_Proc('record'), _Proc('composed'), _Proc('sim')]
    restarted = []

    def restart(old):
        restarted.append(old)
        return _Proc(old.name)
    try:
        inj = Injector(procs, restart, 'composed')
        hung = inj.run('estimator hung', 0.05)
        assert hung.process == 'composed' and procs[1].proc.poll() is None  # continued
        old = procs[1]
        ev = inj.run('estimator killed', 0.05)
        assert ev.process == 'composed' and restarted == [old] and old.proc.returncode == -9
        assert procs[1] is not old and procs[0].proc.poll() is None
    finally:
        for p in procs:
            p.proc.kill()
            p.proc.wait()


def test_the_deployment_option_belongs_to_the_fault_soak():
    from ethd_tools.cli import build_parser, main
    args = build_parser().parse_args(['soak', '--faults', '--deployment', 'composed'])
    assert args.deployment == 'composed'
    assert build_parser().parse_args(['soak', '--faults']).deployment is None
    assert main(['soak', '--deployment', 'separate']) == 2  # refused before anything starts
