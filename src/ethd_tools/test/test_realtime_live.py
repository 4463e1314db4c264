"""
The live node graph in real time: processes stopped, killed and restarted mid-run.

- the five nodes a process each, as ``ros2 run`` starts them: the wall is felt (F_e in the
  controller state, the force on the finger in the truth);
- the estimator (a process of its own) stopped: zero torque within the staleness limit, and
  control back when it is restarted; SIGKILLed and restarted: control back at once, no hold
  for the killed node's ghost in the graph;
- the composed deployment ``ethd up --realtime`` uses on 2 cores: the sim killed and restarted;
- Ctrl-C (or SIGTERM) to ``ethd up``'s process group: a clean stop and a readable bag.
"""

import math
import os
import signal
import time

from graph_observer import Observer
from graph_observer import stamp as _stamp
import pytest
import rclpy

from ethd_bringup.graph_run import prepare, start_graph
from ethd_bringup.process import start, stop_all
from ethd_msgs.msg import ControllerState
from ethd_ros.node_main import PRIORITY_ENV

# Real-time tests depend on the shared 2-core machine's load: they pass alone every time, and
# in a full suite run now and then one falls behind; rerun (pytest-rerunfailures) up to twice.
REALTIME_RERUNS = pytest.mark.flaky(reruns=2, reruns_delay=2)
#: the real-time tests here are about stopping and restarting nodes, not the load: the timing
#: guard at its widest, so that a neighbour's load on a shared machine does not hold the torque
#: at zero (the guard itself: test_controller_live.py), and inputs up to 0.1 s old taken as
#: fresh, also on a machine too slow for 1 kHz (the stale check: test_controller.py)
WIDE_GUARD_SLOW = {'ethd_controller': {'timing_margin': 4.0, 'stale_timeout': 0.1}}


@pytest.fixture(scope='module')
def ros():
    rclpy.init()
    yield
    rclpy.try_shutdown()


@REALTIME_RERUNS
def test_separate_deployment_renders_the_wall(ros, tmp_path):
    """Five processes, the card's deployment: the finger pushed on the wall feels it."""
    # the guard at its widest (timing_margin 4, inputs 0.1 s old fresh): on 2 cores the five
    # processes do not hold the loop within the 9 ms bound (docs: results, real time); this is
    # a test of the data flow between them, the guard's own tests are test_controller_live.py
    _, d = prepare('fig12_smooth', tmp_path, 'realtime', ['duration=60'], WIDE_GUARD_SLOW,
                   record=False, deployment='separate')
    # every node at normal priority, as in the restart test below: with the sim and the
    # controller at SCHED_FIFO (their default) a slow 2-core machine leaves the 300 Hz nodes so
    # little that every scan is late (measured 2026-12-18: 60 s without one OK push)
    env = {**os.environ, PRIORITY_ENV: '0'}
    procs = start_graph(d, 'realtime', env=env, record=False, deployment='separate')
    assert [p.name for p in procs][-1] == 'sim' and len(procs) == 5
    obs = Observer('ethd_test_separate', ('/ethd/controller_state', '/ethd/finger_truth'))
    try:
        def pushed():
            return any(abs(m.contact_force.x) > 2.0 for _, m in obs.got['/ethd/finger_truth'])
        assert obs.spin(60.0, pushed), f'the wall was never pushed: {procs[-1].tail(3)}'
        obs.spin(0.5)
        states = obs.states()
        ok = [s for s in states if s.status == ControllerState.STATUS_OK]
        # the share of OK ticks is the machine's (5-50 % here, even with the guard at its
        # widest; the bench measures it): this asserts the loop ran and the wall came through
        assert ok, 'not one OK tick'
        fe = max(abs(s.env_force.x) for s in ok)
        # (how much of the scenario's 4.5 N comes through is the machine's: the loop is
        # refused on and off; that it comes through at all is the test)
        assert fe > 1.0, 'no F_e while the finger pushed on the wall'
    finally:
        obs.close()
        codes = stop_all(procs)
    assert set(codes.values()) == {0}, codes


@REALTIME_RERUNS
@pytest.mark.parametrize('how', ['sigint', 'sigkill'])
def test_realtime_estimator_stopped_and_restarted(ros, tmp_path, how):
    # the card's deployment: every node a process of its own, at 1 kHz
    _, d = prepare('fig12_smooth', tmp_path, 'realtime', ['duration=120'],
                   WIDE_GUARD_SLOW, record=False, deployment='separate')
    # every node at normal priority: on 2 cores the sim and the controller at SCHED_FIFO (their
    # default) leave the 300 Hz nodes too little to keep the finger fresh (measured: 21.7 %
    # fresh ticks, and in a loaded run under 1 %); this test is about the restart's pick-up
    env = {**os.environ, PRIORITY_ENV: '0'}
    procs = start_graph(d, 'realtime', env=env, record=False, deployment='separate')
    obs = Observer('ethd_test_realtime', ('/ethd/controller_state', '/ethd/finger'))
    try:
        def running():
            # and this observer matched the estimator too: its last estimate is measured below
            return (sum(x.status == 0 and abs(x.torque[0]) > 0 for x in obs.states()) >= 200
                    and len(obs.got['/ethd/finger']) >= 100)
        assert obs.spin(60.0, running), 'control never ran'
        est = next(p for p in procs if p.name == 'estimator')
        with obs.spinning():
            if how == 'sigint':
                assert est.stop() == 0
            else:
                est.proc.kill()
                est.proc.wait()
        gone = time.time()  # stamps are the system clock in real time
        obs.spin(1.0)
        # the last finger state reached the controller by then (it may be newer than the last
        # this observer, a process at normal priority, was given: no stamp of it is used)
        last_finger = max(_stamp(m) for _, m in obs.got['/ethd/finger'])
        assert last_finger <= gone
        after = [s for s in obs.states() if _stamp(s) > gone]
        stale = [s for s in after if s.status == ControllerState.STATUS_STALE]
        assert stale, 'the controller never noticed the estimator had gone'
        limit = WIDE_GUARD_SLOW['ethd_controller']['stale_timeout']
        margin = 0.05  # delivery of what was sent before the stop, and the tick's period
        assert _stamp(stale[0]) - gone <= limit + margin
        nonzero_late = [s for s in after if _stamp(s) > gone + limit + margin and
                        (s.torque[0] != 0.0 or s.torque[1] != 0.0)]
        assert not nonzero_late, 'torque commanded from a stale finger estimate'
        restarted = start('ethd_estimator', 'estimator',
                          ['--ros-args', '--params-file', str(d / 'params.yaml')], d / 'logs',
                          env=env)
        procs[procs.index(est)] = restarted
        n = len(obs.states())
        t_restart = time.monotonic()

        def back():
            ok = [x for x in obs.states()[n:] if x.status == 0 and abs(x.torque[0]) > 0]
            return len(ok) >= 100
        if not obs.spin(30.0, back):
            from collections import Counter
            seen = Counter(x.status_reason for x in obs.states()[n:])
            pytest.fail(f'control did not resume after the restart: {seen.most_common(4)}; '
                        f'estimator log: {restarted.tail(3)}')
        # picked up as soon as the new process runs: no tick held for a killed node's ghost
        # (its publisher stays in the graph until its DDS lease ends, 4 s)
        held = [x for x in obs.states()[n:] if 'more than one publisher' in x.status_reason]
        assert not held, held[0].status_reason
        assert time.monotonic() - t_restart < 15.0
        assert not any(math.isnan(x) for s in obs.states() for x in s.torque)
    finally:
        obs.close()
        codes = stop_all(procs)
    assert set(codes.values()) == {0}, codes


@REALTIME_RERUNS
def test_composed_realtime_runs_and_picks_up_a_restarted_sim(ros, tmp_path):
    """The deployment ``ethd up --realtime`` chooses on 2 cores: the sim killed, restarted."""
    from ethd_bringup.graph_run import ros_args
    from ethd_bringup.nodes import SIM
    _, d = prepare('fig12_smooth', tmp_path, 'realtime', ['duration=120'], WIDE_GUARD_SLOW,
                   record=False, deployment='composed')
    procs = start_graph(d, 'realtime', record=False, deployment='composed')
    assert [p.name for p in procs] == ['composed', 'sim']
    obs = Observer('ethd_test_composed', ('/ethd/controller_state', '/ethd/finger'))
    try:
        def running(start=0):
            ok = [x for x in obs.states()[start:] if x.status == 0 and abs(x.torque[0]) > 0]
            return len(ok) >= 200
        assert obs.spin(60.0, running), f'control never ran: {procs[0].tail(3)}'
        procs[1].proc.kill()  # the motor driver's place: SIGKILL, no goodbye
        procs[1].proc.wait()
        obs.spin(0.5)
        n = len(obs.states())
        obs.spin(0.5)
        assert len(obs.states()) - n <= 5, 'ticks without the sim: the loop is not its clock'
        procs[1] = start(*SIM, [*ros_args(), '--params-file', str(d / 'params.yaml')],
                         d / 'logs')
        n = len(obs.states())
        assert obs.spin(60.0, lambda: running(n)), f'not resumed: {procs[0].tail(3)}'
        assert procs[0].proc.poll() is None, 'the composed nodes died with the sim'
    finally:
        obs.close()
        codes = stop_all(procs)
    assert set(codes.values()) == {0}, codes


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_to_the_process_group_stops_ethd_up_cleanly(tmp_path, sig):
    """A terminal's Ctrl-C (SIGINT to every process at once; or SIGTERM): the bag is readable."""
    import subprocess
    import sys

    from ethd_bag.bag_read import bag_info
    out = tmp_path / 'runs'
    proc = subprocess.Popen(
        [sys.executable, '-m', 'ethd_tools.cli', 'up', 'fig12_smooth', '--realtime',
         '--out', str(out), '--set', 'duration=60'], start_new_session=True,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    logs = out / 'fig12_smooth' / 'logs'
    try:
        deadline = time.monotonic() + 90
        while not ((logs / 'sim.log').exists()
                   and 'graph connected' in (logs / 'sim.log').read_text()):
            assert time.monotonic() < deadline and proc.poll() is None, 'graph did not start'
            time.sleep(0.1)
        time.sleep(3.0)
        os.killpg(proc.pid, sig)   # the whole group, as a terminal does
        time.sleep(0.05)
        os.killpg(proc.pid, sig)   # and a second one during the teardown
        output, _ = proc.communicate(timeout=60)
        assert proc.returncode == 128 + sig, output   # 130 for SIGINT, 143 for SIGTERM
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert 'Traceback' not in output, output
    for log in logs.glob('*.log'):
        text = log.read_text(errors='replace')
        assert 'Traceback' not in text, (log.name, text[-2000:])
    duration, topics = bag_info(out / 'fig12_smooth' / 'bag')
    # the bag keeps what the recorder took before the stop: over a second of the run (how
    # many messages depends on the machine: 500-1000 a second on a normal one, far fewer on
    # one too slow for 1 kHz)
    assert duration > 1.0 and topics['/ethd/controller_state'][1] > 0
