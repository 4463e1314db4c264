"""
The force on the finger stays bounded when a user pushes the live device around, in real time.

The deployment ``ethd up --realtime`` runs on 2 cores (the composed process and the sim), with
the paper's push on the wall in a loop. Two doors that reached 30 N to 1.5 kN on the finger
before the force limit, the gain ramp and the resume ramp existed, each while the finger
pushes on the wall:

- every gain set to the top of its range through the parameter service (``ros2 param set``'s
  path): K_e, B_e, K_t, B_t;
- the control process frozen (SIGSTOP) for 0.3 s: the drive's watchdog zeroes the torque, the
  operator pushes the ring into the wall, and the controller comes back on a ring deep in it.

Each must end with the force on the finger (the sim's truth) at most :data:`FINGER_BOUND`.
"""

import math
import os
import signal

from graph_observer import Observer
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from ethd_bringup.graph_run import prepare, start_graph
from ethd_bringup.process import stop_all
from ethd_controller.force_bound import FORCE_LIMIT
from ethd_msgs.msg import ControllerState
from ethd_tools.param_client import ParamClient

#: N, the largest force on the finger allowed: the force limit on the device's force plus a
#: margin for the finger's and the ring's own dynamics at an impact (the fault soak's bound)
FINGER_BOUND = FORCE_LIMIT + 1.0
#: N, the finger counts as pushing on the wall above this contact force
PUSHING = 2.0
TOPICS = ('/ethd/controller_state', '/ethd/finger_truth')

pytestmark = pytest.mark.flaky(reruns=2, reruns_delay=2)


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    """The composed real-time graph running fig12_smooth in a loop, and an observer."""
    rclpy.init()
    d0 = tmp_path_factory.mktemp('probes')
    _, d = prepare('fig12_smooth', d0, 'realtime', ['loop=true'], {}, record=False,
                   deployment='composed')
    # at normal priority: at their default SCHED_FIFO the sim and the composed process leave
    # this test's observer so little of a slow 2-core machine that it saw no push in 30 s
    # (CI, three attempts); the bound is about the control, not the scheduling
    procs = start_graph(d, 'realtime', env={**os.environ, 'ETHD_RT_PRIORITY': '0'},
                        record=False, deployment='composed')
    obs = Observer('ethd_test_probes', TOPICS)
    try:
        yield procs, obs
    finally:
        obs.close()
        codes = stop_all(procs)
        rclpy.try_shutdown()
    assert set(codes.values()) == {0}, codes


def _force(m):
    return math.hypot(m.contact_force.x, m.contact_force.y)


def _wait_push(obs, timeout=60.0):
    """Spin until the finger pushes on the wall with control running; index of that moment."""
    start = len(obs.got['/ethd/finger_truth'])

    def pushing():
        truth = obs.got['/ethd/finger_truth'][start:]
        ok = [s for s in obs.states()[-50:] if s.status == ControllerState.STATUS_OK]
        return bool(ok) and any(_force(m) > PUSHING for _, m in truth[-20:])
    assert obs.spin(timeout, pushing), 'the finger never pushed on the wall with control on'
    return len(obs.got['/ethd/finger_truth'])


def _peak(obs, since):
    return max(_force(m) for _, m in obs.got['/ethd/finger_truth'][since:])


def test_every_gain_at_its_top_while_pushing(graph):
    procs, obs = graph
    since = _wait_push(obs)
    node = rclpy.create_node('ethd_test_probes_param')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    client = ParamClient(node, '/ethd_controller', executor=executor)
    changes = {'k_e': '[100000.0, 100000.0]', 'b_e': '[1000.0, 1000.0]',
               'k_t': '[1000.0, 1000.0]', 'b_t': '[100.0, 100.0]'}
    for name, value in changes.items():
        assert client.set(name, value) == (True, ''), name
        obs.spin(0.05)
    obs.spin(2.0)
    peak = _peak(obs, since)
    after = obs.states()[-1500:]
    assert peak <= FINGER_BOUND, f'{peak:.1f} N on the finger after the gains went to the top'
    assert not any(math.isnan(t) for s in after for t in s.torque)
    # the device's force stayed within its limit whatever the gains asked
    assert max(math.hypot(s.env_force.x, s.env_force.y) for s in after) <= FORCE_LIMIT + 1e-6
    for name, value in (('k_e', '[1000.0, 1000.0]'), ('b_e', '[10.0, 10.0]'),
                        ('k_t', '[20.0, 15.0]'), ('b_t', '[0.65, 0.3]')):
        assert client.set(name, value) == (True, ''), name
    node.destroy_node()


def test_a_frozen_controller_resumes_on_a_ring_deep_in_the_wall(graph):
    procs, obs = graph
    composed = next(p for p in procs if p.name == 'composed')
    _wait_push(obs)
    n = len(obs.states())
    os.kill(composed.proc.pid, signal.SIGSTOP)
    try:
        obs.spin(0.3)
    finally:
        os.kill(composed.proc.pid, signal.SIGCONT)
    since = len(obs.got['/ethd/finger_truth'])
    obs.spin(2.0)
    resumed = [s for s in obs.states()[n:] if s.status == ControllerState.STATUS_OK]
    assert resumed, 'control never resumed after the freeze'
    peak = _peak(obs, since)
    print(f'{peak:.2f} N on the finger at most after the freeze')
    assert peak <= FINGER_BOUND, f'{peak:.1f} N on the finger when control resumed'
