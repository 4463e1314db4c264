"""
The drive node's ros2_control backend against a stand-in of ros2_control's two topics.

The stand-in (this test's node) speaks what a controller manager with a joint_state_broadcaster
(``use_local_topics: true``) and a forward_command_controller named ``effort_controller``
would: joint states on ``/joint_state_broadcaster/joint_states`` at 500 Hz with the hardware's
joint names (``right_motor`` first: matched by name, not position), and it takes the efforts on
``/effort_controller/commands`` (std_msgs/Float64MultiArray, the controller's joint order:
``right_motor, left_motor``). The drive node, a process of its own, must republish the joint
states under the device's names with the broadcaster's stamps and the set-point it sent as
effort, forward each torque command in the controller's order (limited to the device file's
torque limit), and send zeros once the commands stop (a forward_command_controller holds its
last command).
"""

from __future__ import annotations

import threading
import time

import numpy as np
from proc_helpers import wait_until
import pytest
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ethd_bringup.process import start, stop_all, wait_for_nodes
from ethd_device.joints import JOINT_NAMES
from ethd_ros.qos import stream_qos
from ethd_ros.stamps import to_ns
from ethd_ros.wire import M, WirePublisher, header, subscribe


@pytest.fixture
def stand_in(tmp_path):
    rclpy.init()
    drive = start('ethd_drive', 'drive', [
        '--ros-args', '-p', 'backend:=ros2_control', '-p', 'wait_subscribers:=1',
        '-p', 'hardware_joints:=[left_motor, right_motor]',
        '-p', 'command_joints:=[right_motor, left_motor]'], tmp_path)
    node = rclpy.create_node('ethd_test_ros2_control')
    st = {'commands': [], 'states': [], 'stop': False, 'torques': True, 'k': 0}
    node.create_subscription(Float64MultiArray, '/effort_controller/commands',
                             lambda m: st['commands'].append((time.monotonic(), list(m.data))),
                             10)
    subscribe(node, JointState, 'joint_states', lambda m: st['states'].append(m),
              stream_qos())
    # as the joint_state_broadcaster publishes: reliable (the system default QoS)
    hw = WirePublisher(node, JointState, '/joint_state_broadcaster/joint_states', False,
                       QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    tau = WirePublisher(node, JointState, 'ethd/joint_torques', False)

    def broadcast() -> None:
        st['k'] += 1
        k = st['k']
        hw.publish(M.JointState(header=header(1_000_000 * k, 'base'),
                                name=['right_motor', 'left_motor'],
                                position=np.array([2.0, 1.0 + 1e-4 * k]),
                                velocity=np.array([-0.5, 0.25]), effort=np.zeros(0)))

    def command() -> None:
        if st['torques']:
            tau.publish(M.JointState(header=header(time.time_ns(), 'base'),
                                     name=list(JOINT_NAMES), position=np.zeros(0),
                                     velocity=np.zeros(0), effort=np.array([1.5, -9.0])))
    node.create_timer(0.002, broadcast)
    node.create_timer(0.002, command)
    ex = rclpy.executors.SingleThreadedExecutor()
    ex.add_node(node)

    def spin() -> None:
        while not st['stop']:
            ex.spin_once(timeout_sec=0.01)
    t = threading.Thread(target=spin, daemon=True)
    t.start()
    assert wait_for_nodes({'ethd_drive'}, 30.0) == {'ethd_drive'}
    yield st, drive
    st['stop'] = True
    t.join(2.0)
    stop_all([drive])
    node.destroy_node()
    rclpy.try_shutdown()


def test_states_republished_and_efforts_forwarded_in_the_controllers_order(stand_in):
    st, drive = stand_in
    assert wait_until(lambda: len(st['states']) > 200 and len(st['commands']) > 100, 30.0), \
        f"states {len(st['states'])}, commands {len(st['commands'])}: {drive.tail(6)}"
    m = st['states'][-1]
    assert list(m.name) == list(JOINT_NAMES)
    # joint1 is left_motor (1.0 + 1e-4 k), joint2 right_motor (2.0), by name
    k = to_ns(m.header.stamp) // 1_000_000
    assert m.position[0] == pytest.approx(1.0 + 1e-4 * k) and m.position[1] == 2.0
    assert list(m.velocity) == [0.25, -0.5]
    # the command 1.5 / -9.0 N.m, joint2 limited to the device file's 4 N.m, in the
    # controller's order: right_motor (joint2) first
    assert st['commands'][-1][1] == [-4.0, 1.5]
    assert any(list(s.effort) == [1.5, -4.0] for s in st['states'][-50:])
    # the commands stop: zeros, again and again, within the torque timeout and a few periods
    st['torques'] = False
    t0 = time.monotonic()
    assert wait_until(lambda: any(t > t0 and c == [0.0, 0.0] for t, c in st['commands']), 5.0)
    first = next(t for t, c in st['commands'] if t > t0 and c == [0.0, 0.0])
    print(f'commands stopped -> zero effort forwarded after {(first - t0) * 1e3:.1f} ms')
    time.sleep(0.3)
    assert [c for t, c in st['commands'] if t > first + 0.05] and all(
        c == [0.0, 0.0] for t, c in st['commands'] if t > first)
    assert all(list(s.effort) == [0.0, 0.0] for s in st['states'][-20:])
