"""
The controller node watching its own timing and its inputs' sources, in real time, over DDS.

The controller runs in its own process; this test stands in for the sim, the estimator and the
virtual environment and publishes one tick's three inputs every 2 ms. The inputs are always
younger than ``stale_timeout`` (20 ms), so the stale checks pass them; for a while the joint
states are stamped 15 ms in the past (a slow chain), which puts the loop's effective delay
past the bound its gains tolerate (9.0 ms): the controller must command zero torque with
STATUS_TIMING and a reason, then, once the timing is good again, wait and ramp its torque in.
A second publisher on an input (a second graph, a bag player) gives zero torque too.
"""

from __future__ import annotations

import time

from fake_chain import FakeChain, running
import numpy as np
import pytest
import rclpy

from ethd_bringup.process import start, stop_all, wait_for_nodes
from ethd_msgs.msg import ControllerState
from ethd_ros.qos import stream_qos


@pytest.fixture
def controller(tmp_path, request):
    rclpy.init()
    extra = getattr(request, 'param', [])
    proc = start('ethd_controller', 'controller',
                 ['--ros-args', '-p', 'timing:=realtime', *extra], tmp_path)
    assert wait_for_nodes({'ethd_controller'}, 30.0) == {'ethd_controller'}
    yield proc
    stop_all([proc])
    rclpy.try_shutdown()


# real time on a shared 2-core machine: rerun when a neighbour's load slows the stand-in chain
# the fallback itself: no gain schedule (by default a loop this late runs with scheduled gains,
# unit-tested in test_timing_guard.py)
@pytest.mark.flaky(reruns=2, reruns_delay=2)
@pytest.mark.parametrize('controller', [['-p', 'gain_schedule_max:=1.0']], indirect=True)
def test_slow_loop_falls_back_with_a_reason_and_ramps_back(controller):
    node = rclpy.create_node('ethd_test_fake_chain')
    states: list[tuple[float, int, float, str, float, float]] = []
    node.create_subscription(
        ControllerState, 'ethd/controller_state',
        lambda m: states.append((time.monotonic(), m.status, float(np.abs(m.torque).max()),
                                 m.status_reason, m.loop_delay, m.delay_bound)),
        stream_qos(writer=True))
    chain = FakeChain(node)
    with running(node, chain):
        end = time.monotonic() + 20.0
        while time.monotonic() < end and sum(1 for s in states if s[1] == 0) < 500:
            time.sleep(0.05)
        good = [s for s in states if s[1] == 0]
        assert len(good) >= 500, f'no steady OK ticks: {states[-1:]}'
        full = good[-1][2]
        assert full > 0.0

        t_slow = time.monotonic()
        # 11 ms old on arrival: fresh for the stale check (20 ms), too slow for the loop (the
        # delay, latency + 1.5 periods, is over the 6.3 ms bound)
        chain.lag = 0.011
        time.sleep(1.0)
        slow = [s for s in states if s[0] > t_slow + 0.5]
        assert slow and all(s[2] == 0.0 for s in slow), slow[:3]   # zero torque throughout
        # held for the timing; a fake chain late by another 9 ms on a loaded machine also
        # makes a tick stale: zero torque too, for the other reason
        timing = [s for s in slow if s[1] == 3]
        assert len(timing) > 0.5 * len(slow) and all(s[1] in (1, 3) for s in slow), slow[:3]
        assert 'loop timing' in timing[-1][3] and timing[-1][4] > timing[-1][5]

        t_back = time.monotonic()
        chain.lag = 0.0
        time.sleep(2.5)
        after = [s for s in states if s[0] > t_back]
        first_ok = next(i for i, s in enumerate(after) if s[1] == 0)
        assert after[first_ok][0] - t_back >= 0.2  # waited for the timing to hold
        assert after[first_ok][2] < 0.2 * full      # and ramped in: no jump
        assert after[-1][1] == 0 and after[-1][2] == pytest.approx(full, rel=0.05)
    node.destroy_node()


# the timing guard at its widest: this test is about the inputs' sources, not the load
@pytest.mark.parametrize('controller', [['-p', 'timing_margin:=4.0']], indirect=True)
def test_a_second_source_on_an_input_gives_zero_torque_a_silent_one_does_not(controller):
    from sensor_msgs.msg import JointState
    node = rclpy.create_node('ethd_test_fake_chain')
    states: list[tuple[float, int, str]] = []
    node.create_subscription(
        ControllerState, 'ethd/controller_state',
        lambda m: states.append((time.monotonic(), m.status, m.status_reason)),
        stream_qos(writer=True))
    other = rclpy.create_node('ethd_test_second_sim')
    with running(node, FakeChain(node)):
        end = time.monotonic() + 20.0
        while time.monotonic() < end and sum(1 for s in states if s[1] == 0) < 200:
            time.sleep(0.05)
        assert sum(1 for s in states if s[1] == 0) >= 200
        t0 = time.monotonic()
        pub = other.create_publisher(JointState, 'joint_states', stream_qos(writer=True))
        time.sleep(2.0)
        # a silent second publisher (a killed node's ghost until its lease ends): control on
        silent = [s for s in states if s[0] > t0 + 1.0]
        assert silent and all(s[1] == 0 for s in silent), silent[:3]
        # the second source publishes: older stamps among the chain's, zero torque
        t0 = time.monotonic()
        msg = JointState(name=['joint1', 'joint2'], position=[0.0, 0.0], velocity=[0.0, 0.0],
                         effort=[0.0, 0.0])
        while time.monotonic() < t0 + 2.0:
            ns = time.time_ns() - 500_000_000
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
            pub.publish(msg)
            time.sleep(0.005)
        late = [s for s in states if t0 + 1.5 < s[0] < t0 + 2.0]
        assert late and all(s[1] == 2 for s in late), late[:3]
        assert 'more than one publisher on /joint_states (2)' in late[-1][2]
        other.destroy_publisher(pub)
        t1 = time.monotonic()
        time.sleep(2.0)
        assert [s for s in states if s[0] > t1 + 1.5][-1][1] == 0
    other.destroy_node()
    node.destroy_node()
