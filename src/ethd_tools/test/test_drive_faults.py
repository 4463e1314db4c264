"""
The drive node on emulated CiA 402 drives, faults through the bus, every part a process.

The emulated drives (``ethd_drive emulated_drives``, the device's physics holding the finger at
rest) and the drive node (``ethd_drive drive``) run as processes of their own on the emulated
bus (``udp_loopback``, this domain's port); the test stands in for the controller (torque
commands on ``ethd/joint_torques``) and listens to ``joint_states``, and on the bus itself
(a :class:`~ethd_drive.loopback_bus.LoopbackBus` of its own: SYNC, EMCY frames). Each fault
must end in zero torque: an EMCY from a drive (the drive node stops both drives at the next
SYNC, the joint states go NaN so the controller refuses the ticks, the error code in the
diagnostics), a drive's heartbeat lost (after the consumer time), the torque commands stopping
(quick stop after ``torque_timeout``, re-enabled once they come again), and the drive node
killed (the drives' SYNC watchdog: EMCY 0x8700 after the last SYNC). The times measured are
printed (``pytest -s``); the bounds asserted are loose (a loaded 2-core machine), the
sequence is what is checked.
"""

from __future__ import annotations

import math
import os
import signal
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from ethd_drive.device_file import load_device_file
from ethd_drive.loopback_bus import GROUP, LoopbackBus
import numpy as np
from proc_helpers import wait_until
import pytest
import rclpy
from sensor_msgs.msg import JointState
import yaml

from ethd_bringup.graph_run import bus_port
from ethd_bringup.process import start, stop_all, wait_for_nodes
from ethd_device.joints import JOINT_NAMES
from ethd_ros.qos import stream_qos
from ethd_ros.wire import M, WirePublisher, header, subscribe

PORT = bus_port(int(os.environ['ROS_DOMAIN_ID']))


def _scenario(tmp_path):
    f = tmp_path / 'rest.yaml'
    f.write_text(yaml.safe_dump({
        'name': 'drive_faults', 'duration': 120.0, 'seed': 0,
        'trajectory': [[0.0, -0.03, 0.42]],
        'scene': {'objects': [{'id': 'wall', 'type': 'half_plane', 'point': [0.015, 0.0],
                               'normal': [-1.0, 0.0]}]}}))
    return f


class BusListener:
    """The test's own node on the emulated bus: when each SYNC and EMCY came."""

    def __init__(self) -> None:
        self.bus = LoopbackBus(GROUP, PORT)
        self.syncs: list[float] = []
        self.emcy: list[tuple[float, int, int]] = []  # (time, node id, code)
        self.waited: list[float] = []  # s: what the drives' SYNC watchdogs waited (EMCY 0x8700)
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            msg = self.bus.recv(0.05)
            if msg is None:
                continue
            if msg.arbitration_id == 0x80 and msg.dlc == 0:
                self.syncs.append(time.monotonic())
            elif 0x81 <= msg.arbitration_id <= 0xFF and msg.dlc == 8:
                code = int.from_bytes(bytes(msg.data[:2]), 'little')
                self.emcy.append((time.monotonic(), msg.arbitration_id - 0x80, code))
                if code == 0x8700:
                    self.waited.append(int.from_bytes(bytes(msg.data[3:7]), 'little') * 1e-6)

    def close(self) -> None:
        self._stop.set()
        self._t.join(2.0)
        self.bus.shutdown()


@pytest.fixture
def rig(tmp_path):
    """The emulated drives, the drive node, the test's node, torque commands, the bus."""
    rclpy.init()
    scn = _scenario(tmp_path)
    emu = start('ethd_drive', 'emulated_drives',
                ['--ros-args', '-p', f'scenario:={scn}', '-p', f'bus_port:={PORT}'], tmp_path)
    time.sleep(1.0)
    drive = start('ethd_drive', 'drive', ['--ros-args', '-p', f'bus_port:={PORT}', '-p',
                                          'wait_subscribers:=1'], tmp_path)
    node = rclpy.create_node('ethd_test_drive_faults')
    got: list[tuple[float, tuple, tuple]] = []
    diag: list[dict[str, str]] = []
    subscribe(node, JointState, 'joint_states',
              lambda m: got.append((time.monotonic(), tuple(m.position), tuple(m.effort))),
              stream_qos())
    node.create_subscription(DiagnosticArray, 'diagnostics', lambda m: diag.extend(
        {kv.key: kv.value for kv in s.values} for s in m.status), 10)
    pub = WirePublisher(node, JointState, 'ethd/joint_torques', False)
    rig = {'on': True, 'tau': (0.05, -0.05), 'got': got, 'diag': diag, 'emu': emu,
           'drive': drive, 'bus': BusListener(), 'node': node}

    def publish() -> None:
        if rig['on']:
            pub.publish(M.JointState(header=header(time.time_ns(), 'base'),
                                     name=list(JOINT_NAMES), position=np.zeros(0),
                                     velocity=np.zeros(0), effort=np.array(rig['tau'])))
    node.create_timer(0.002, publish)
    ex = rclpy.executors.SingleThreadedExecutor()
    ex.add_node(node)
    spin = threading.Thread(target=lambda: _spin(ex, rig), daemon=True)
    spin.start()
    assert wait_for_nodes({'ethd_drive', 'ethd_drive_emulator'}, 30.0) == \
        {'ethd_drive', 'ethd_drive_emulator'}
    yield rig
    rig['stop'] = True
    spin.join(2.0)
    rig['bus'].close()
    stop_all([p for p in (drive, emu) if p.proc.poll() is None])
    node.destroy_node()
    rclpy.try_shutdown()


def _spin(ex, rig) -> None:
    while not rig.get('stop'):
        ex.spin_once(timeout_sec=0.01)


def _finite(sample) -> bool:
    return all(math.isfinite(v) for v in sample[1])


def _running(rig) -> None:
    got = rig['got']
    assert wait_until(lambda: sum(1 for s in got[-600:] if _finite(s)) >= 500, 30.0), \
        f"the drives never ran: {got[-2:]}; drive log: {rig['drive'].tail(8)}"
    # the effort reported is the set-point applied, exactly as sent
    assert any(s[2] == (0.05, -0.05) for s in got[-50:]), got[-3:]


def _stopped_after(rig, t0: float) -> tuple[float, float]:
    """S from ``t0`` to the first NaN joint state and to the first zero effort."""
    got = rig['got']
    assert wait_until(lambda: any(s[0] > t0 and not _finite(s) for s in got), 5.0), got[-3:]
    nan_at = next(s[0] for s in got if s[0] > t0 and not _finite(s))
    zero_at = next(s[0] for s in got if s[0] > t0 and s[2] == (0.0, 0.0))
    return nan_at - t0, zero_at - t0


def _param(name: str, value: str) -> None:
    import subprocess
    import sys
    r = subprocess.run([sys.executable, '-m', 'ethd_tools.cli', 'param', 'set',
                        '/ethd_drive_emulator', name, value], capture_output=True, text=True,
                       timeout=30)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.flaky(reruns=1, reruns_delay=2)
def test_emcy_stops_both_drives_and_is_reported(rig):
    _running(rig)
    _param('fault', 'emcy joint1 0x2310')
    t0 = time.monotonic()  # the EMCY went out before the parameter call returned
    nan_s, zero_s = _stopped_after(rig, t0 - 0.5)
    assert wait_until(lambda: any(x.get('joint1_error_code') == '0x2310' for x in rig['diag']),
                      5.0), rig['diag'][-1:]
    d = [x for x in rig['diag'] if x.get('joint1_error_code') == '0x2310']
    assert 'EMCY 0x2310' in d[-1]['joint1_fault'] and 'reaction_emcy_ms' in d[-1], d[-1]
    print(f"EMCY -> the drive node's quick stop out {d[-1]['reaction_emcy_ms']} ms after the "
          'EMCY came')
    time.sleep(1.5)
    assert all(not _finite(s) and s[2] == (0.0, 0.0) for s in rig['got'][-100:])  # latched


@pytest.mark.flaky(reruns=1, reruns_delay=2)
def test_heartbeat_lost_stops_the_drives(rig):
    _running(rig)
    _param('fault', 'heartbeat joint2')
    t0 = time.monotonic()
    nan_s, zero_s = _stopped_after(rig, t0)
    consumer = load_device_file().heartbeat_consumer
    print(f'heartbeat stopped -> joint states NaN {nan_s * 1e3:.1f} ms (consumer time '
          f'{consumer * 1e3:.0f} ms; the param round trip included)')
    assert nan_s < consumer + 1.0
    assert wait_until(lambda: any('heartbeat lost' in x.get('joint2_fault', '')
                                  for x in rig['diag']), 5.0), rig['diag'][-1:]


@pytest.mark.flaky(reruns=1, reruns_delay=2)
def test_stale_commands_stop_then_fresh_ones_resume(rig):
    _running(rig)
    rig['on'] = False
    t0 = time.monotonic()
    nan_s, zero_s = _stopped_after(rig, t0)
    timeout = load_device_file().torque_timeout
    print(f'commands stopped -> zero effort {zero_s * 1e3:.1f} ms, NaN {nan_s * 1e3:.1f} ms '
          f'(torque_timeout {timeout * 1e3:.0f} ms)')
    assert zero_s >= timeout * 0.5 and nan_s < timeout + 0.5
    rig['tau'] = (0.02, 0.02)
    rig['on'] = True
    t1 = time.monotonic()
    assert wait_until(lambda: any(s[0] > t1 and _finite(s) and s[2] == (0.02, 0.02)
                                  for s in rig['got']), 5.0), rig['got'][-3:]


@pytest.mark.flaky(reruns=1, reruns_delay=2)
def test_drive_node_killed_the_drives_stop_themselves(rig):
    _running(rig)
    bus = rig['bus']
    os.kill(rig['drive'].proc.pid, signal.SIGKILL)
    rig['drive'].proc.wait(10)
    assert wait_until(lambda: len(bus.waited) >= 2, 5.0), (bus.emcy, rig['emu'].tail(6))
    timeout = load_device_file().torque_timeout
    # each drive says how long it waited for a SYNC (its own clock: the test's thread may be
    # late to read the frames on a loaded machine)
    print(f"drive node killed: each drive stopped itself after "
          f"{', '.join(f'{w * 1e3:.1f}' for w in bus.waited[:2])} ms without SYNC (watchdog "
          f'{timeout * 1e3:.0f} ms, checked every period)')
    assert len({n for _, n, c in bus.emcy if c == 0x8700}) == 2, rig['emu'].tail(8)
    assert all(timeout <= w < timeout + 0.5 for w in bus.waited[:2]), rig['emu'].tail(8)
