"""
The /ethd_drive_emulator node: two emulated CiA 402 drives on the bus, the device's physics.

Testing without hardware: the device file's two drives (:class:`ethd_drive.emulated_drive.
EmulatedDrive`, canopen's LocalNode each) on its bus (``udp_loopback``: every process of the
machine on the same group and port), their motors and encoders the joints of the sim's physics
(:class:`ethd_sim.physics.Physics`: the device, the operator's finger and the contact) playing
the ``scenario``. The world advances one period per SYNC: at each SYNC the drives latch their
RPDOs and send the TPDOs of the state at the SYNC, the node publishes that state's
``ethd/finger_truth`` (stamped with the master's stamp of that SYNC, which the master sends on
the emulated bus just before it, so that the truth carries the joint state's stamp; else at
the SYNC's arrival: the ring driver's sim backend scans it, the recorder keeps it), then
integrates one period with the drives' torques.
When the SYNC stops for longer than the drives' watchdog (the device file's
``torque_timeout``) they stop themselves (quick stop, EMCY 0x8700) and the world runs on on
this node's own clock with zero torque, so that the scenario still ends; the node exits when
it has played it (``exit_when_done``). The scenario's ``delay`` keys are not applied: the bus
is the delay here.

Faults on demand, at run time: ``ethd param set /ethd_drive_emulator fault 'emcy joint1
0x2310'`` (the drive goes to FAULT and sends the EMCY), ``'following joint2'`` (EMCY 0x8611),
``'heartbeat joint1'`` (its heartbeat stops).
"""

from __future__ import annotations

import math
import struct
import threading
import time
from typing import Any

import canopen
from rclpy.node import Node

from ethd_device.device import DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.joints import JOINT_NAMES
from ethd_drive.canopen_master import STAMP_COB_ID
from ethd_drive.device_file import load_device_file
from ethd_drive.emulated_drive import EmulatedDrive
from ethd_drive.loopback_bus import FastNetwork, open_bus
from ethd_msgs.msg import FingerTruth
from ethd_ros.node_main import LOOP_PRIORITY, run_node
from ethd_ros.params import NodeParams, Param
from ethd_ros.wire import M, WirePublisher, header, point, vec
from ethd_sim.physics import Physics
from ethd_sim.scenario import load_scenario
from ethd_sim.trajectory import LoopedTrajectory

#: the node's name (the package's other node, the drive node, is ``ethd_drive``)
NODE = 'ethd_drive_emulator'
FAULTS = ('emcy', 'following', 'heartbeat')

PARAMS = [
    Param('device_file', '', "the device file (empty: the bundled emulated device's)",
          read_only=True),
    Param('scenario', 'fig12_smooth', 'the scenario the physics plays (a bundled name or a '
          'YAML path)', read_only=True),
    Param('bus_port', 0, "the udp_loopback port (0: the device file's)", lo=0, hi=65535,
          read_only=True),
    Param('exit_when_done', True, 'stop the node once the scenario has been played'),
    Param('fault', '', "a fault now: 'emcy JOINT [CODE]', 'following JOINT' or 'heartbeat "
          "JOINT' (JOINT: joint1, joint2); set again to inject again"),
]


def parse_fault(text: str) -> tuple[str, int, int] | None:
    """
    ``'emcy joint1 0x2310'`` -> ('emcy', 0, 0x2310); '' -> None.

    :raises ConfigError: not a fault of :data:`FAULTS` on a joint of the device.
    """
    parts = text.split()
    if not parts:
        return None
    if parts[0] not in FAULTS or len(parts) not in (2, 3) or parts[1] not in JOINT_NAMES:
        raise ConfigError(f"fault: expected 'emcy JOINT [CODE]', 'following JOINT' or "
                          f"'heartbeat JOINT' with JOINT one of {', '.join(JOINT_NAMES)}, got "
                          f'{text!r}')
    try:
        code = int(parts[2], 0) if len(parts) == 3 else 0x2310
    except ValueError:
        raise ConfigError(f'fault: error code {parts[2]!r} is not a number') from None
    if not 0x1000 <= code <= 0xFFFF:
        raise ConfigError(f'fault: error code 0x{code:X} outside 0x1000-0xFFFF')
    return parts[0], JOINT_NAMES.index(parts[1]), code


class EmulatorNode(Node):
    """The emulated drives and the world they move (see the module's text)."""

    def __init__(self) -> None:
        """Load the device file and the scenario; the bus opens from a timer."""
        super().__init__(NODE)
        self.params = p = NodeParams(self, PARAMS, validate=lambda v: parse_fault(v['fault']),
                                     apply=self._apply)
        # the hardware's stand-in: a loaded host must not slow it down (SCHED_FIFO, as the
        # sim's loop, unless ETHD_RT_PRIORITY says otherwise)
        self.loop_priority = LOOP_PRIORITY
        self.device = load_device_file(p['device_file'] or None)
        self.scn = load_scenario(p['scenario'])
        self.dt = self.scn.physics.dt
        if not math.isclose(self.dt, self.device.sync_period, rel_tol=1e-9):
            raise ConfigError(f'the scenario steps {self.dt:g} s, the device file syncs every '
                              f'{self.device.sync_period:g} s: they must be the same')
        traj = self.scn.trajectory
        if self.scn.loop:
            traj = LoopedTrajectory(traj, self.scn.duration)
        self.phys = Physics(DeviceParams(), self.scn.finger, self.scn.physics, traj)
        self.n_steps = math.inf if self.scn.loop else int(round(self.scn.duration / self.dt)) + 1
        self.k = 0
        self.pub_truth = WirePublisher(self, FingerTruth, 'ethd/finger_truth', False)
        self.drives: list[EmulatedDrive] = []
        self.network: canopen.Network | None = None
        self._step_lock = threading.Lock()
        self._last_sync = -math.inf  # monotonic s
        self._stamp: int | None = None  # ns: the master's stamp of the coming SYNC
        self._done = threading.Event()
        self._loop: threading.Thread | None = None
        self.own_clock_steps = 0
        self._open_timer = self.create_timer(0.0, self._open)
        self.get_logger().info(f"scenario '{self.scn.name}' on the emulated drives "
                               f'({self.scn.duration:g} s)')

    def _apply(self, values: dict[str, Any], changed: set[str]) -> None:
        if 'fault' in changed and self.drives:
            fault = parse_fault(values['fault'])
            if fault is not None:
                kind, i, code = fault
                self.drives[i].inject(kind, code)

    def _open(self) -> None:
        self._open_timer.cancel()
        d = self.device
        port = self.params['bus_port'] or d.port
        self.network = FastNetwork(open_bus(d.interface, d.channel, port, d.bitrate))
        self.network.connect()
        zero = d.emulated_zero()
        log = self.get_logger().warning
        for j, z in zip(d.joints, zero):
            self.drives.append(EmulatedDrive(self.network, j, d.master_node_id, z,
                                             d.torque_timeout, log))
        self._update_joints()
        self.network.subscribe(STAMP_COB_ID, self._on_stamp)
        self.network.subscribe(0x80, self._on_sync)
        self._loop = threading.Thread(target=self._watch, name='ethd_emulator', daemon=True)
        self._loop.start()
        self.get_logger().info(f'{len(self.drives)} drives on {d.interface} {d.channel}:'
                               f'{port}, waiting for SYNC')

    def _on_stamp(self, can_id: int, data: bytes, timestamp: float) -> None:
        if len(data) == 8:
            self._stamp = struct.unpack('<q', bytes(data))[0]

    def _update_joints(self) -> None:
        out = self.phys.output()
        for i, drive in enumerate(self.drives):
            drive.q, drive.dq = self.phys.q[i], out.dq_meas[i]

    def _on_sync(self, can_id: int, data: bytes, timestamp: float) -> None:
        """A SYNC (the bus's thread): one world step, at once."""
        self._last_sync = time.monotonic()
        if not self._done.is_set():
            try:
                self._step(self._stamp or time.time_ns())
            except Exception:  # the context went down under a publish: a stop
                if self.context.ok():
                    raise

    def _watch(self) -> None:
        """Between SYNCs: the drives' watchdogs; without SYNC, the world on this clock."""
        own_deadline = None
        try:
            while not self._done.is_set() and self.context.ok():
                time.sleep(self.dt if own_deadline is None else
                           max(0.0, own_deadline - time.monotonic()))
                if time.monotonic() - self._last_sync < 2.0 * self.dt:
                    own_deadline = None
                    continue
                lost = [d.check_sync() for d in self.drives]
                if not any(lost):
                    own_deadline = None
                    continue
                if own_deadline is None:
                    own_deadline = time.monotonic()
                own_deadline += self.dt
                self.own_clock_steps += 1
                self._step(None)
        except Exception:  # the context went down under a publish: a stop, not a failure
            if self.context.ok():
                raise

    def _step(self, stamp: int | None) -> None:
        """One period: at a SYNC stamped ``stamp`` (ns), or on the own clock (None)."""
        with self._step_lock:
            self._step_locked(stamp)

    def _step_locked(self, stamp: int | None) -> None:
        self._update_joints()
        if stamp is not None:
            for drive in self.drives:
                drive.on_sync()
        o = self.phys.output()
        hdr = header(stamp or time.time_ns(), 'base')
        self.pub_truth.publish(M.FingerTruth(
            header=hdr, seq=self.k, position=point(*o.finger), velocity=vec(*o.finger_vel),
            radius=float(self.scn.finger.radius), contact_force=vec(*o.contact_force),
            position_ring=point(o.finger[0] - o.ring[0], o.finger[1] - o.ring[1]),
            ring_position=point(*o.ring), reference=point(*o.reference)))
        self.phys.step(tuple(d.joint_torque() for d in self.drives))
        self.k += 1
        if self.k >= self.n_steps:
            self._done.set()
            self.get_logger().info(f"scenario '{self.scn.name}' played: {self.k} steps "
                                   f'({self.own_clock_steps} on its own clock, without SYNC)')
            if self.params['exit_when_done']:
                self.context.try_shutdown()

    def close(self) -> None:
        """Stop the loop, leave the bus."""
        self._done.set()
        if self._loop is not None:
            self._loop.join(timeout=1.0)
        for drive in self.drives:
            drive.node.nmt.stop_heartbeat()
        if self.network is not None:
            self.network.disconnect()


def main(args: list[str] | None = None) -> None:
    """Run the emulated drives."""
    def build() -> EmulatorNode:
        try:
            return EmulatorNode()
        except ConfigError as exc:
            raise ConfigError(f'ethd_drive_emulator: {exc}') from None
    run_node(build, args)
