"""
The live node graph in lockstep: separate processes over DDS, parameters through the real services.

- every topic at its rate (sim time), control_mode flipped both ways from this process, bad
  parameter values refused with a reason;
- one node stopped by SIGINT while the others keep running and later stop cleanly;
- the serial backend of the ring driver publishes only good frames.

The real-time graphs are in ``test_realtime_live.py``: a pytest process (and ROS domain) of
their own under ``make test``.
"""

import os
import signal

from graph_observer import TOPICS, Observer
from graph_observer import stamp as _stamp
import pytest
import rclpy

from ethd_bringup.graph_run import prepare, start_graph
from ethd_bringup.process import start, stop_all
from ethd_msgs.msg import ControllerState
from ethd_tools.param_client import ParamClient


@pytest.fixture(scope='module')
def ros():
    rclpy.init()
    yield
    rclpy.try_shutdown()


@pytest.fixture
def lockstep_graph(ros, tmp_path):
    # a dead node is released after 0.5 s here (ethd up waits longer: load never changes a run)
    quick = {n: {'lockstep_timeout': 0.5} for n in ('ethd_estimator', 'ethd_controller')}
    _, d = prepare('fig12_smooth', tmp_path, 'lockstep', ['duration=120'], quick, record=False)
    procs = start_graph(d, 'lockstep', record=False)
    obs = Observer('ethd_test_lockstep', reliable=True)
    yield procs, obs
    obs.close()
    stop_all(procs)


def test_lockstep_graph_rates_mode_flip_and_bad_parameters(lockstep_graph):
    procs, obs = lockstep_graph
    assert obs.spin(60.0, lambda: len(obs.states()) > 1500), 'the graph did not run'
    # every topic at its rate, in sim time
    for topic, (_, rate) in TOPICS.items():
        stamps = [_stamp(m) for _, m in obs.got[topic]][-1000:]
        measured = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        assert measured == pytest.approx(rate, rel=0.01), topic
    pc = ParamClient(obs.node, 'ethd_controller', executor=obs.executor)
    for new in ('switch', 'smooth'):
        assert pc.set('control_mode', new) == (True, '')
        answered = _stamp(obs.states()[-1])  # sim time when the service answered
        assert obs.spin(10.0, lambda new=new: obs.states()[-1].mode == new)
        states = obs.states()
        i = max(i for i, s in enumerate(states) if s.mode != new) + 1
        assert _stamp(states[i]) - answered <= 0.010, 'new mode not shown within 10 ms'
        # a clean change: the old law's last tick is the one just before
        assert _stamp(states[i]) - _stamp(states[i - 1]) == pytest.approx(0.001)
        assert all(s.mode == new for s in states[i:])
        assert pc.get(['control_mode']) == {'control_mode': new}
    # refused with a reason; the old mode keeps running
    for name, text, why in (('control_mode', 'fuzzy', 'not one of'),
                            ('alpha', '.nan', 'nan'),
                            ('k_t', '[20.0, -1.0]', 'below the minimum'),
                            ('alpha', 'abc', 'type'),
                            ('finger_radius_max', '0.02', 'out of range'),
                            # in range, but the core's cross-check refuses it
                            ('finger_radius', '0.012', 'must be smaller than ring_radius'),
                            ('rate', '500.0', 'read-only')):
        ok, reason = pc.set(name, text)
        assert not ok and why in reason.lower(), (name, reason)
    n = len(obs.states())
    obs.spin(1.0)
    assert {s.mode for s in obs.states()[n:]} == {'smooth'}
    assert all(s.status == ControllerState.STATUS_OK for s in obs.states()[n:])


@pytest.mark.parametrize('victim', ['ring_driver', 'estimator', 'virtual_env', 'controller',
                                    'sim'])
def test_one_node_stopped_by_sigint_leaves_the_others_running(lockstep_graph, victim):
    procs, obs = lockstep_graph
    # (and this observer matched the victim's own topic: its last message is measured below)
    watched = {'virtual_env': '/ethd/contact', 'estimator': '/ethd/finger'}.get(victim)
    assert obs.spin(60.0, lambda: len(obs.states()) > 200 and (
        watched is None or len(obs.got[watched]) > 50))
    node = next(p for p in procs if p.name == victim)
    assert node.stop() == 0
    obs.spin(3.0)
    for p in procs:
        if p is not node:
            assert p.proc.poll() is None, f'{p.name} died with the {victim}: {p.tail()}'
    if victim in ('virtual_env', 'estimator'):
        # the controller, missing an input, commands zero torque and says why
        topic = '/ethd/contact' if victim == 'virtual_env' else '/ethd/finger'
        last = max(_stamp(m) for _, m in obs.got[topic])
        # the ticks before the next scan's step do not need a new state (the last one is
        # extrapolated, its model used from the next step): the ones after it do
        late = [s for s in obs.states() if _stamp(s) > last + 0.005]
        assert late, 'lockstep stalled: no tick without the missing input'
        assert all(s.torque[0] == 0.0 and s.torque[1] == 0.0 for s in late)
        assert all(s.status == ControllerState.STATUS_STALE for s in late)
    obs.close()
    codes = stop_all([p for p in procs if p is not node])
    assert set(codes.values()) == {0}, codes


def test_serial_backend_node_publishes_only_good_frames(ros, tmp_path):

    from ethd_ring_driver.serial_protocol import encode_frame
    master, slave = os.openpty()
    node = start('ethd_ring_driver', 'ring_driver', [
        '--ros-args', '-p', 'backend:=serial', '-p', f'port:={os.ttyname(slave)}'], tmp_path)
    obs = Observer('ethd_test_serial')
    try:
        assert obs.spin(20.0, lambda: obs.node.count_publishers('/ethd/proximity') > 0)
        obs.spin(1.0)
        bad = bytearray(encode_frame(3, [9] * 16))
        bad[7] ^= 0x40
        os.write(master, encode_frame(1, [500] * 16) + b'\x13\x37junk\xa5' + bytes(bad) +
                 encode_frame(2, list(range(100, 116))))
        assert obs.spin(10.0, lambda: len(obs.got['/ethd/proximity']) >= 2)
        obs.spin(1.5)
        scans = [m for _, m in obs.got['/ethd/proximity']]
        assert [list(m.counts) for m in scans] == [[500] * 16, list(range(100, 116))]
    finally:
        obs.close()
        node.proc.send_signal(signal.SIGINT)
        node.proc.wait(15)
        os.close(master)
        os.close(slave)
    log = node.log.read_text()
    assert '1 bad CRC' in log and 'garbage bytes skipped' in log
