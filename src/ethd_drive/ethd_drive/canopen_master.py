"""
The CANopen master of the two drives: configuration, CiA 402 state machine, the SYNC cycle.

No rclpy (the node's side is :mod:`ethd_drive.canopen_backend`, the calibration's
:mod:`ethd_drive.calibrate`). On :meth:`CanopenMaster.connect`, for each drive (canopen's
RemoteNode with the device file's dictionary): wait until its SDO server answers, NMT
PRE-OPERATIONAL, check the motor rated torque (0x6076) against the device file's
``torque_constant * rated_current`` (1 % tolerance), write the max torque (0x6072, from
``torque_limit``), the mode (0x6060 = 10, cyclic synchronous torque), its heartbeat (0x1017 =
``heartbeat.producer``) and its consumer of the master's (0x1016:1 = master id, ``consumer``),
and the PDOs (canopen's PdoMap, written by SDO):

- RPDO 1, synchronous (type 1): controlword 0x6040 (16 bit), target torque 0x6071 (16 bit);
- TPDO 1, synchronous (type 1): statusword 0x6041 (16), position actual 0x6064 (32);
- TPDO 2, synchronous (type 1): velocity actual 0x606C (32), torque actual 0x6077 (16);
- the other PDOs disabled;

then the master's heartbeat starts and NMT OPERATIONAL. :meth:`enable` walks the state
machine to OPERATION ENABLED by SDO. :meth:`run` is the cycle, on a thread of its own sleeping
to absolute deadlines: each period it asks for the set-points, sends each drive's RPDO
(controlword and target torque) then the SYNC, and waits for both drives' TPDOs of that SYNC;
the sample is stamped with the SYNC's send time. On the emulated bus (``udp_loopback``) that
stamp goes out just before each SYNC in a frame of the TIME object's id (0x100, 8 bytes: ns,
system clock), so that the emulated world's ground truth carries the joint state's stamp; a
real bus does not carry it (it would only load the bus). Every cycle it checks each drive's
heartbeat (missing longer than ``heartbeat.consumer``: a fault) and the EMCYs (a fault with the
drive's error code). On a fault or a stop: quick stop (controlword 0x0002, target torque 0) at
the next SYNC, then disable voltage (0x0000): SWITCH ON DISABLED. After a stale command the
drives re-enable by themselves once commands are fresh again (shutdown, switch on, enable
operation, one per cycle); so they do after a communication fault (a heartbeat lost, or an
EMCY of the communication classes, :data:`COMMUNICATION_CODES`: a lost SYNC, a lost heartbeat
at the drive) once the drive's heartbeat has been back for :data:`RECOVER`; any other EMCY
stays until the node restarts.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
import logging
import math
import struct
import threading
import time
from typing import Any

import canopen

from ethd_device.errors import ConfigError, EthdError
from ethd_drive import cia402 as c
from ethd_drive.backend import Sample
from ethd_drive.device_file import DeviceFile, JointDrive
from ethd_drive.loopback_bus import FastNetwork, open_bus
from ethd_drive.object_dictionary import load_dictionary
from ethd_drive.torque_gate import Decision

log = logging.getLogger('ethd_drive.master')

_TPDO1 = struct.Struct('<Hi')   # statusword, position
_TPDO2 = struct.Struct('<ih')   # velocity, torque actual
_RPDO1 = struct.Struct('<Hh')   # controlword, target torque
#: the emulated bus's stamp of each SYNC (the TIME object's COB-ID), ns
STAMP_COB_ID = 0x100
_STAMP = struct.Struct('<q')
#: SYNCs out without all their TPDOs before the oldest counts as missed
MAX_OUTSTANDING = 4
#: EMCY codes of the communication faults, which the drives recover from (CiA 301: 0x81xx
#: communication, 0x8700 SYNC controller)
COMMUNICATION_CODES = range(0x8100, 0x81FF + 1), range(0x8700, 0x87FF + 1)
#: s the drive's heartbeat must have been back before a communication fault clears
RECOVER = 0.25


class DriveError(EthdError):
    """A drive does not answer, refuses its configuration or does not enable."""


@dataclass
class DriveLink:
    """The master's view of one drive."""

    joint: JointDrive
    node: Any
    status: int = 0
    position: int = 0
    velocity: int = 0
    torque_actual: int = 0
    got: int = 0                # TPDOs of the current SYNC received (bit 0: TPDO 1, 1: TPDO 2)
    heartbeat: float = math.nan  # monotonic s of the last heartbeat
    nmt: int = 0
    fault: str = ''             # why the drive is stopped for good ('' none)
    comm_fault: str = ''        # a communication fault: cleared once the heartbeat is back
    comm_since: float = math.nan  # monotonic s of the communication fault
    error_code: int = 0
    emcy_at: float = math.nan   # monotonic s of the first EMCY (reaction time)
    controlword: int = c.CW_ENABLE_OPERATION
    times: list[float] = field(default_factory=list)

    @property
    def state(self) -> str:
        """The drive's CiA 402 state, as its last statusword says."""
        return c.state_of(self.status)


class CanopenMaster:
    """The CANopen master of the device file's two drives (see the module's text)."""

    def __init__(self, device: DeviceFile, port: int = 0,
                 report: Callable[[str], None] = log.warning) -> None:
        """:param port: ``udp_loopback``'s port (0: the device file's)."""
        self.device = device
        self.port = port or device.port
        self.report = report
        self.network: canopen.Network | None = None
        self.links: list[DriveLink] = []
        self._heartbeat_task: Any = None
        self._cond = threading.Condition()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.cycles = 0
        self.missed = 0              # SYNCs whose TPDOs did not all come in time
        self.overruns = 0
        self.rtt: list[float] = []   # s, SYNC -> last TPDO of the cycle (the bus round trip)
        self.stopped_reason = ''     # why the drives are stopped now ('' running)
        self.reaction: dict[str, float] = {}  # fault -> s from its detection to the stop sent
        self.send_stamps = device.interface == 'udp_loopback'
        # the SYNCs out whose TPDOs have not all come: (stamp, monotonic, effort to report)
        self._cycles: deque[tuple[int, float, tuple[float, float]]] = deque()
        self._q = (math.nan, math.nan)
        self._publish: Callable[[Sample], None] = lambda sample: None

    # --- configuration ------------------------------------------------------------------------
    def connect(self, timeout: float = 10.0) -> None:
        """Open the bus, find both drives, configure them, NMT OPERATIONAL (module's text)."""
        d = self.device
        try:
            bus = open_bus(d.interface, d.channel, self.port, d.bitrate)
        except Exception as exc:  # noqa: BLE001 - python-can raises its own and OSError
            raise DriveError(f'bus {d.interface} {d.channel}: {exc}') from None
        self.network = FastNetwork(bus)
        self.network.connect()
        for j in d.joints:
            node = self.network.add_node(j.node_id, load_dictionary(j.eds, j.node_id))
            link = DriveLink(j, node)
            self.links.append(link)
        end = time.monotonic() + timeout
        for link in self.links:
            self._wait_sdo(link, end)
        for link in self.links:
            self._configure(link)
        self._heartbeat_task = self.network.send_periodic(
            0x700 + d.master_node_id, [0x05], d.heartbeat_producer)
        for link in self.links:
            n = link.joint.node_id
            self.network.subscribe(0x180 + n, self._tpdo(link, 0))
            self.network.subscribe(0x280 + n, self._tpdo(link, 1))
            link.node.nmt.add_heartbeat_callback(self._heartbeat(link))
            link.node.emcy.add_callback(self._emcy(link))
            link.heartbeat = time.monotonic()
            link.node.nmt.state = 'OPERATIONAL'

    def _wait_sdo(self, link: DriveLink, end: float) -> None:
        sdo_log = logging.getLogger('canopen.sdo.client')
        quiet = sdo_log.level
        sdo_log.setLevel(logging.CRITICAL)  # each unanswered try logs a timeout: expected here
        try:
            self._ask(link, end)
        finally:
            sdo_log.setLevel(quiet)

    def _ask(self, link: DriveLink, end: float) -> None:
        while True:
            try:
                link.node.sdo.RESPONSE_TIMEOUT = 0.3
                _ = link.node.sdo[0x1000].raw
                return
            except (canopen.SdoCommunicationError, canopen.SdoAbortedError) as exc:
                if time.monotonic() > end:
                    raise DriveError(f'drive {link.joint.name} (node {link.joint.node_id}) '
                                     f'does not answer on {self.device.interface} '
                                     f'{self.device.channel}: {exc}') from None

    def _sdo(self, link: DriveLink, index: int, sub: int | None, value: int) -> None:
        try:
            obj = link.node.sdo[index] if sub is None else link.node.sdo[index][sub]
            obj.raw = value
        except (canopen.SdoCommunicationError, canopen.SdoAbortedError) as exc:
            raise DriveError(f'drive {link.joint.name}: writing 0x{index:04X}'
                             f"{'' if sub is None else f':{sub}'} = {value}: {exc}") from None

    def _read(self, link: DriveLink, index: int) -> int:
        try:
            return int(link.node.sdo[index].raw)
        except (canopen.SdoCommunicationError, canopen.SdoAbortedError) as exc:
            raise DriveError(f'drive {link.joint.name}: reading 0x{index:04X}: {exc}') from None

    def _configure(self, link: DriveLink) -> None:
        j, d = link.joint, self.device
        link.node.sdo.RESPONSE_TIMEOUT = 1.0
        link.node.nmt.state = 'PRE-OPERATIONAL'
        rated = self._read(link, c.MOTOR_RATED_TORQUE) / 1000.0
        if not math.isclose(rated, j.rated_torque, rel_tol=0.01):
            raise ConfigError(f'drive {j.name}: its motor rated torque (0x6076) is '
                              f'{rated * 1e3:.1f} mN.m, the device file says '
                              f'{j.rated_torque * 1e3:.1f} mN.m (torque_constant x '
                              'rated_current): fix one of them')
        self._sdo(link, c.MAX_TORQUE, None, j.max_torque_per_mille())
        self._sdo(link, c.MODES_OF_OPERATION, None, c.MODE_CST)
        self._sdo(link, c.PRODUCER_HEARTBEAT, None, int(round(d.heartbeat_producer * 1000)))
        self._sdo(link, c.CONSUMER_HEARTBEAT, 1, (d.master_node_id << 16)
                  | int(round(d.heartbeat_consumer * 1000)))
        try:
            for maps, layout in ((link.node.rpdo, {1: (c.CONTROLWORD, c.TARGET_TORQUE)}),
                                 (link.node.tpdo, {1: (c.STATUSWORD, c.POSITION_ACTUAL),
                                                   2: (c.VELOCITY_ACTUAL, c.TORQUE_ACTUAL)})):
                for n, pdo in maps.map.items():
                    pdo.clear()
                    pdo.cob_id = pdo.predefined_cob_id
                    pdo.trans_type = 1
                    pdo.enabled = n in layout
                    for index in layout.get(n, ()):
                        pdo.add_variable(index)
                maps.save()
                for pdo in maps.map.values():  # the cycle decodes the TPDOs itself
                    if pdo.enabled and pdo.cob_id in self.network.subscribers:
                        self.network.unsubscribe(pdo.cob_id, pdo.on_message)
        except (canopen.SdoCommunicationError, canopen.SdoAbortedError) as exc:
            raise DriveError(f'drive {j.name}: PDO mapping refused: {exc}') from None

    # --- callbacks (the bus's thread) ----------------------------------------------------------
    def _tpdo(self, link: DriveLink, which: int) -> Callable[[int, bytes, float], None]:
        def on(can_id: int, data: bytes, timestamp: float) -> None:
            with self._cond:
                if which == 0 and len(data) >= _TPDO1.size:
                    link.status, link.position = _TPDO1.unpack_from(data)
                elif which == 1 and len(data) >= _TPDO2.size:
                    link.velocity, link.torque_actual = _TPDO2.unpack_from(data)
                link.got |= 1 << which
                if not all(lk.got == 3 for lk in self.links):
                    return
                for lk in self.links:
                    lk.got = 0
                if not self._cycles:
                    return
                cycle = self._cycles.popleft()  # the oldest SYNC out: the drives answer in order
                snap = [(lk.status, lk.position, lk.velocity) for lk in self.links]
            self._complete(cycle, snap)
        return on

    def _complete(self, cycle: tuple[int, float, tuple[float, float]],
                  snap: list[tuple[int, int, int]]) -> None:
        """Both drives' TPDOs of a SYNC came: publish its sample (the bus's thread)."""
        stamp, t0, applied = cycle
        self.rtt.append(time.monotonic() - t0)
        if len(self.rtt) > 5000:
            del self.rtt[:1000]
        pos = tuple(lk.joint.angle(p) for lk, (_, p, _) in zip(self.links, snap))
        vel = tuple(lk.joint.velocity(v) for lk, (_, _, v) in zip(self.links, snap))
        self._q = pos
        enabled = all(c.state_of(st) == c.OPERATION_ENABLED for st, _, _ in snap)
        nan2 = (math.nan, math.nan)
        self._publish(Sample(stamp, pos if enabled else nan2, vel if enabled else nan2, applied))

    def _heartbeat(self, link: DriveLink) -> Callable[[int], None]:
        def on(state: int) -> None:
            link.heartbeat = time.monotonic()
            link.nmt = state
        return on

    def _emcy(self, link: DriveLink) -> Callable[[Any], None]:
        def on(err: Any) -> None:
            if err.code & 0xFF00 == 0:
                return  # error reset
            link.error_code = err.code
            text = (f'EMCY 0x{err.code:04X} ({c.error_text(err.code)}), error register '
                    f'0x{err.register:02X}')
            if any(err.code in r for r in COMMUNICATION_CODES):
                if not link.comm_fault:
                    link.emcy_at = time.monotonic()
                link.comm_fault, link.comm_since = text, time.monotonic()
                self.report(f'drive {link.joint.name} (node {link.joint.node_id}): {text}: '
                            'quick stop, then disabled until its heartbeat is back')
            elif not link.fault:
                link.emcy_at = time.monotonic()
                link.fault = text
                self.report(f'drive {link.joint.name} (node {link.joint.node_id}): '
                            f'{link.fault}: quick stop, then disabled')
        return on

    # --- state machine ------------------------------------------------------------------------
    def enable(self, timeout: float = 2.0) -> None:
        """Walk both drives to OPERATION ENABLED by SDO (the SYNC cycle not yet running)."""
        for link in self.links:
            end = time.monotonic() + timeout
            while True:
                state = c.state_of(self._read(link, c.STATUSWORD))
                if state == c.OPERATION_ENABLED:
                    break
                if time.monotonic() > end:
                    code = self._read(link, c.ERROR_CODE)
                    raise DriveError(f'drive {link.joint.name} does not enable: {state}'
                                     + (f', error 0x{code:04X} ({c.error_text(code)})'
                                        if code else ''))
                cw = c.towards_enabled(state)
                if cw is None:
                    time.sleep(0.01)
                    continue
                if cw == c.CW_FAULT_RESET:
                    self._sdo(link, c.CONTROLWORD, None, 0)
                self._sdo(link, c.CONTROLWORD, None, cw)
            link.controlword = c.CW_ENABLE_OPERATION
            link.status = c.statusword_of(c.OPERATION_ENABLED)

    def positions(self) -> list[int]:
        """The drives' position counts (0x6064) read by SDO (no SYNC needed)."""
        return [self._read(link, c.POSITION_ACTUAL) for link in self.links]

    # --- the cycle ----------------------------------------------------------------------------
    def start(self, decide: Callable[[tuple[float, float]], Decision],
              publish: Callable[[Sample], None]) -> None:
        """Start :meth:`run` on a thread of its own."""
        self._thread = threading.Thread(target=self.run, args=(decide, publish),
                                        name='ethd_drive_sync', daemon=True)
        self._thread.start()

    def run(self, decide: Callable[[tuple[float, float]], Decision],
            publish: Callable[[Sample], None]) -> None:
        """
        The SYNC cycle until :meth:`close` (see the module's text).

        This thread sends; the bus's thread publishes a cycle's sample as soon as both drives'
        TPDOs of its SYNC are in (no hand-over between threads on the way back), also when they
        come after the next SYNC has gone out (a loaded host): the drives answer the SYNCs in
        order, so a complete set of TPDOs is the oldest SYNC's without an answer; a SYNC
        unanswered while :data:`MAX_OUTSTANDING` newer ones went out is counted missed.
        """
        period = self.device.sync_period
        self._publish = publish
        applied = (0.0, 0.0)   # the set-points the drives latched at the last SYNC
        deadline = time.monotonic()
        while not self._stop.is_set():
            deadline += period
            delay = deadline - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -10 * period:
                lost = int(-delay / period)
                self.overruns += lost
                deadline += lost * period
            dec = decide(self._q)
            sent = self._send(dec, time.monotonic())
            stamp = time.time_ns()
            with self._cond:
                while len(self._cycles) >= MAX_OUTSTANDING:
                    self._cycles.popleft()
                    self.missed += 1  # its TPDOs never all came
                self._cycles.append((stamp, time.monotonic(), applied))
            if self.send_stamps:
                self.network.send_message(STAMP_COB_ID, _STAMP.pack(stamp))
            self.network.send_message(0x80, b'')
            self.cycles += 1
            applied = sent

    def _send(self, dec: Decision, now: float) -> tuple[float, float]:
        """This cycle's RPDOs; the set-points the drives will latch at the SYNC (N.m)."""
        why = ''
        for link in self.links:
            silent = now - link.heartbeat
            if math.isfinite(link.heartbeat) and silent > self.device.heartbeat_consumer:
                if not link.comm_fault.startswith('heartbeat'):
                    link.emcy_at = now
                    link.comm_fault = (f'heartbeat lost: none for {silent * 1e3:.0f} ms '
                                       '(consumer time '
                                       f'{self.device.heartbeat_consumer * 1e3:.0f} ms)')
                    self.report(f'drive {link.joint.name} (node {link.joint.node_id}): '
                                f'{link.comm_fault}: quick stop, then disabled')
                link.comm_since = now
            elif link.comm_fault and now - link.comm_since > RECOVER:
                self.report(f'drive {link.joint.name}: its heartbeat is back: '
                            f'{link.comm_fault} cleared, re-enabling')
                link.comm_fault = ''
            fault = link.fault or link.comm_fault
            why = why or (f'{link.joint.name}: {fault}' if fault else '')
        why = why or (dec.reason if dec.stop else '')
        if why and not self.stopped_reason:
            self.report(f'stopping the drives: {why}')
            for link in self.links:
                fault = link.fault or link.comm_fault
                if math.isfinite(link.emcy_at) and fault:
                    self.reaction[fault.split(' ')[0].lower()] = now - link.emcy_at
        self.stopped_reason = why
        out = []
        for link, tau in zip(self.links, dec.torque):
            state = link.state
            if why:
                # quick stop while enabled, then disable voltage: SWITCH ON DISABLED
                cw = c.CW_QUICK_STOP if state == c.OPERATION_ENABLED else c.CW_DISABLE_VOLTAGE
                tau = 0.0
            elif state != c.OPERATION_ENABLED:
                cw = c.towards_enabled(state) or c.CW_SHUTDOWN  # fresh again: re-enable
                if state in (c.FAULT, c.FAULT_REACTION_ACTIVE):
                    cw = c.CW_DISABLE_VOLTAGE
                tau = 0.0
            else:
                cw = c.CW_ENABLE_OPERATION
            link.controlword = cw
            raw = link.joint.per_mille(tau)
            self.network.send_message(0x200 + link.joint.node_id, _RPDO1.pack(cw, raw))
            out.append(float(tau))
        return (out[0], out[1])

    def close(self) -> None:
        """Stop the cycle; quick stop and disable both drives; NMT pre-operational; bus off."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        if self.network is None:
            return
        try:
            for link in self.links:  # RPDO + SYNC: applied at once by a synchronous drive
                self.network.send_message(0x200 + link.joint.node_id,
                                          _RPDO1.pack(c.CW_QUICK_STOP, 0))
            self.network.send_message(0x80, b'')
            for link in self.links:
                self.network.send_message(0x200 + link.joint.node_id,
                                          _RPDO1.pack(c.CW_DISABLE_VOLTAGE, 0))
            self.network.send_message(0x80, b'')
            for link in self.links:
                link.node.sdo.RESPONSE_TIMEOUT = 0.05
                try:
                    link.node.sdo[c.CONTROLWORD].raw = c.CW_DISABLE_VOLTAGE
                except (canopen.SdoCommunicationError, canopen.SdoAbortedError):
                    pass  # gone: its own watchdogs stop it
                link.node.nmt.send_command(0x80)  # PRE-OPERATIONAL
            if self._heartbeat_task is not None:
                self._heartbeat_task.stop()
        finally:
            self.network.disconnect()
            self.network = None
