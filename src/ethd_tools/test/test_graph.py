"""
Real processes over DDS: installed executables, fixed node names, SIGINT, messages.

Executables sit where ros2 run looks, and every custom message crosses a process boundary field
for field. That each node comes up under its fixed name in '/' and stops with code 0 on SIGINT
(and SIGTERM), without a traceback: ``src/ethd_ros/test/test_clean_stop.py``.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest
import rclpy

from ethd_bringup.process import find_executable

EXECUTABLES = [
    ('ethd_ring_driver', 'ring_driver'), ('ethd_estimator', 'estimator'),
    ('ethd_virtual_env', 'virtual_env'), ('ethd_controller', 'controller'), ('ethd_sim', 'sim'),
]
PACKAGES = ['ethd_msgs', 'ethd_ros', 'ethd_device', 'ethd_ring_driver', 'ethd_estimator',
            'ethd_virtual_env', 'ethd_controller', 'ethd_sim', 'ethd_bag', 'ethd_analysis',
            'ethd_bringup', 'ethd_tools']


@pytest.fixture(scope='module')
def ros_node():
    rclpy.init()
    node = rclpy.create_node('ethd_test_observer')
    yield node
    node.destroy_node()
    rclpy.try_shutdown()


def _wait_for(predicate, node, timeout=15.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
        if predicate():
            return True
    return False


@pytest.mark.parametrize('pkg,exe', EXECUTABLES)
def test_executable_installed_where_ros2_run_looks(pkg, exe):
    path = find_executable(pkg, exe)
    assert path.parent.name == pkg and path.parent.parent.name == 'lib'


def test_every_package_in_ament_index():
    from ament_index_python.packages import get_packages_with_prefixes
    pkgs = get_packages_with_prefixes()
    for p in PACKAGES:
        assert p in pkgs, p


PUBLISHER = textwrap.dedent("""
    import sys, time, math
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy
    from ethd_msgs.msg import (ProximityScan, FingerState, ContactState, ControllerState,
                               FingerTruth)
    rclpy.init()
    n = rclpy.create_node('ethd_test_publisher')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    msgs = {}
    m = ProximityScan(); m.header.frame_id = 'ring'; m.header.stamp.sec = 7; m.seq = 3
    m.counts = [i * 100 for i in range(16)]; m.angles = [i * 0.39 for i in range(16)]
    m.ring_radius = 0.012; msgs['ProximityScan'] = m
    m = FingerState(); m.header.frame_id = 'base'; m.seq = 4; m.valid = True
    m.position_ring.x = 0.001; m.position_base.y = 0.42; m.velocity.x = 0.3
    m.radius = math.nan; m.measurement_age = 0.002; m.method = FingerState.METHOD_CIRCLE_FIT
    m.sensors_used = 15; msgs['FingerState'] = m
    m = ContactState(); m.d_finger = -0.001; m.d_ring = 0.002; m.normal.x = 1.0
    m.closest_point.x = 0.015; m.object_id = 'wall'; m.finger_radius = 0.0075
    msgs['ContactState'] = m
    m = ControllerState(); m.mode = 'smooth'; m.beta = 0.01; m.tracking_force.x = 0.5
    m.env_force.x = -2.0; m.ring_position.y = 0.42; m.finger_position.x = 0.01
    m.torque = [0.1, -0.2]; m.status = ControllerState.STATUS_STALE; m.status_reason = 'x'
    msgs['ControllerState'] = m
    m = FingerTruth(); m.position.x = 0.02; m.radius = 0.0075; m.contact_force.x = -1.5
    msgs['FingerTruth'] = m
    pubs = {k: n.create_publisher(type(v), '/ethd_test/' + k, qos) for k, v in msgs.items()}
    for k, v in msgs.items():
        pubs[k].publish(v)
    try:
        end = time.time() + 20
        while time.time() < end:
            rclpy.spin_once(n, timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        n.destroy_node()
        rclpy.try_shutdown()
""")


def _fields(msg):
    out = {}
    for name in msg.get_fields_and_field_types():
        v = getattr(msg, name)
        if hasattr(v, 'get_fields_and_field_types'):
            out[name] = _fields(v)
        elif hasattr(v, 'tolist'):
            out[name] = v.tolist()
        else:
            out[name] = list(v) if isinstance(v, (list, tuple)) else v
    return out


def test_every_custom_message_crosses_processes(ros_node):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    from ethd_msgs import msg as M
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got = {}
    names = ['ProximityScan', 'FingerState', 'ContactState', 'ControllerState', 'FingerTruth']
    subs = [ros_node.create_subscription(getattr(M, k), '/ethd_test/' + k,
                                         lambda m, k=k: got.setdefault(k, m), qos)
            for k in names]
    proc = subprocess.Popen([sys.executable, '-c', PUBLISHER], env=dict(os.environ),
                            stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: len(got) == len(names), ros_node, 20.0), sorted(got)
    finally:
        proc.send_signal(signal.SIGINT)  # a clean exit leaves no stale shared-memory locks
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        for s in subs:
            ros_node.destroy_subscription(s)
    f = {k: _fields(v) for k, v in got.items()}
    assert f['ProximityScan']['counts'] == [i * 100 for i in range(16)]
    assert f['ProximityScan']['angles'] == pytest.approx([i * 0.39 for i in range(16)])
    assert f['ProximityScan']['header']['frame_id'] == 'ring'
    assert f['ProximityScan']['header']['stamp']['sec'] == 7
    assert f['FingerState']['valid'] is True and f['FingerState']['sensors_used'] == 15
    assert f['FingerState']['method'] == M.FingerState.METHOD_CIRCLE_FIT
    assert f['FingerState']['velocity']['x'] == 0.3
    assert f['FingerState']['radius'] != f['FingerState']['radius']  # NaN survives
    assert f['ContactState']['object_id'] == 'wall' and f['ContactState']['d_finger'] == -0.001
    assert f['ContactState']['closest_point']['x'] == 0.015
    assert f['ControllerState']['mode'] == 'smooth'
    assert f['ControllerState']['torque'] == [0.1, -0.2]
    assert f['ControllerState']['env_force']['x'] == -2.0
    assert f['ControllerState']['status'] == M.ControllerState.STATUS_STALE
    assert f['FingerTruth']['contact_force']['x'] == -1.5
    assert f['FingerTruth']['radius'] == 0.0075
