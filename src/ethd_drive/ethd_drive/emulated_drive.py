"""
An emulated CiA 402 servo drive on a CAN bus: canopen's LocalNode with a drive's behaviour.

Each :class:`EmulatedDrive` is one node on the bus with the drive object dictionary
(:mod:`ethd_drive.object_dictionary`): an SDO server, NMT slave and heartbeat producer
(canopen's), and what a drive adds:

- the CiA 402 state machine (:func:`ethd_drive.cia402.next_state`) driven by the controlword,
  by SDO (0x6040) or in RPDO 1; the statusword (0x6041) shows the state;
- cyclic synchronous torque mode (0x6060 = 10): the RPDOs received between two SYNCs are
  latched at the SYNC (synchronous, transmission type 1), their target torque (0x6071,
  thousandths of 0x6076, limited by 0x6072) is the motor torque over the next period, in
  OPERATION ENABLED only; at each SYNC the TPDOs (as mapped by the master: 0x1A00-0x1A03) carry
  the encoder count (0x6064), the velocity (0x606C) and the statusword sampled at the SYNC;
- its motor and encoder are the joint of :mod:`ethd_sim.physics` (the caller steps the physics
  once per SYNC with :meth:`EmulatedDrive.joint_torque`);
- monitoring: the master's heartbeat (0x1016) and the SYNC (missing longer than the watchdog:
  the device file's ``torque_timeout``) -> quick stop, then SWITCH ON DISABLED, EMCY 0x8130 /
  0x8700 (how long it waited in the EMCY's manufacturer-specific bytes, microseconds); a fault
  on demand (:meth:`EmulatedDrive.inject`): an EMCY with its error code (FAULT,
  zero torque), its own heartbeat stopped, or a following error (EMCY 0x8611).

Quick stop in torque mode is emulated as the torque going to zero at once and the drive moving
on to SWITCH ON DISABLED at the next SYNC (quick stop option code 2 with a zero-length ramp).
No rclpy here.
"""

from __future__ import annotations

from collections.abc import Callable
import logging
import struct
import threading
import time

import canopen

from ethd_drive import cia402 as c
from ethd_drive.device_file import JointDrive
from ethd_drive.object_dictionary import load_dictionary

log = logging.getLogger('ethd_drive.emulated')

_STRUCT = {8: 'B', 16: 'H', 32: 'I'}
_SIGNED = {c.POSITION_ACTUAL, c.VELOCITY_ACTUAL, c.TARGET_TORQUE, c.TORQUE_ACTUAL,
           c.MODES_OF_OPERATION, c.MODES_DISPLAY}


def _fmt(index: int, bits: int) -> str:
    f = _STRUCT[bits]
    return f.lower() if index in _SIGNED else f


class EmulatedDrive:
    """One emulated CiA 402 drive (see the module's text)."""

    def __init__(self, network: canopen.Network, joint: JointDrive, master_id: int,
                 zero: float, sync_watchdog: float,
                 report: Callable[[str], None] = log.warning) -> None:
        """
        Add the drive's node to ``network``.

        :param zero: rad, the joint angle of encoder count 0.
        :param sync_watchdog: s without a SYNC (once they started) before a quick stop.
        :param report: where the drive's events go (a line each).
        """
        self.joint = joint
        self.zero = zero
        self.master_id = master_id
        self.sync_watchdog = sync_watchdog
        self.report = report
        rated = int(round(joint.rated_torque * 1000.0))
        self.node = canopen.LocalNode(joint.node_id, load_dictionary(joint.eds, joint.node_id,
                                                                     rated))
        network.add_node(self.node)
        self.network = network
        self.lock = threading.RLock()
        self.state = c.SWITCH_ON_DISABLED
        self.mode = 0
        self.controlword = 0
        self.target = 0          # thousandths of the rated torque, latched at the last SYNC
        self.applied = 0         # the same, applied over the current period
        self.error_code = 0
        self.q = 0.0             # rad, the joint (set by the caller each step)
        self.dq = 0.0
        self._rpdo: dict[int, list[tuple[int, int, str]]] = {}  # cob id -> [(index, sub, fmt)]
        self._pending: dict[int, bytes] = {}
        self._last_master_hb = None
        self._last_sync = None
        self.heartbeat_silenced = False
        self._max_torque = 1000          # 0x6072 (thousandths), as written by SDO
        self._consumer: float | None = None  # s, 0x1016:1 for the master, as written
        self.node.add_write_callback(self._on_write)
        self.node.add_read_callback(self._on_read)
        network.subscribe(0x700 + master_id, self._on_master_heartbeat)
        network.subscribe(0, self._on_nmt)
        self.node.nmt.state = 'PRE-OPERATIONAL'
        network.send_message(0x700 + joint.node_id, [0])  # boot-up

    # --- SDO ----------------------------------------------------------------------------------
    def _on_read(self, index: int, subindex: int, od: object) -> int | None:
        with self.lock:
            return {c.STATUSWORD: c.statusword_of(self.state),
                    c.POSITION_ACTUAL: self.position(),
                    c.VELOCITY_ACTUAL: self.velocity(),
                    c.MODES_DISPLAY: self.mode,
                    c.TORQUE_ACTUAL: self.applied,
                    c.ERROR_CODE: self.error_code,
                    c.CONTROLWORD: self.controlword}.get(index)

    def _on_write(self, index: int, subindex: int, od: object, data: bytes) -> None:
        if index == c.MAX_TORQUE:
            self._max_torque = struct.unpack('<H', bytes(data))[0]
        elif index == c.CONSUMER_HEARTBEAT and subindex == 1:
            raw = struct.unpack('<I', bytes(data))[0]
            ms = raw & 0xFFFF
            self._consumer = ms / 1000.0 if ms and (raw >> 16) & 0x7F == self.master_id \
                else None
        elif index == c.CONTROLWORD:
            self._controlword(struct.unpack('<H', bytes(data))[0])
        elif index == c.MODES_OF_OPERATION:
            self.mode = struct.unpack('<b', bytes(data))[0]

    def _controlword(self, cw: int) -> None:
        with self.lock:
            edge = bool(cw & 0x80) and not self.controlword & 0x80
            before = self.state
            self.state = c.next_state(self.state, cw, edge)
            if before == c.SWITCHED_ON and self.state == c.OPERATION_ENABLED and \
                    self.mode != c.MODE_CST:
                self.state = before  # refuse to enable outside CST
                self.report(f'drive {self.joint.node_id}: enable refused, mode '
                            f'{self.mode} is not CST ({c.MODE_CST})')
            if self.state != c.OPERATION_ENABLED:
                self.target = self.applied = 0
            if before == c.FAULT and self.state != c.FAULT:
                self.error_code = 0
            self.controlword = cw

    # --- NMT and heartbeats -------------------------------------------------------------------
    def _on_nmt(self, can_id: int, data: bytes, timestamp: float) -> None:
        if len(data) >= 2 and data[1] in (0, self.joint.node_id) and data[0] == 1:
            self._configure_pdos()

    def _on_master_heartbeat(self, can_id: int, data: bytes, timestamp: float) -> None:
        self._last_master_hb = time.monotonic()


    # --- PDOs ---------------------------------------------------------------------------------
    def _mapping(self, base: int, n: int) -> list[tuple[int, int, str]]:
        count = self.node.get_data(base + n, 0)[0]
        out = []
        for sub in range(1, count + 1):
            entry = struct.unpack('<I', self.node.get_data(base + n, sub))[0]
            index, subindex, bits = entry >> 16, (entry >> 8) & 0xFF, entry & 0xFF
            out.append((index, subindex, _fmt(index, bits)))
        return out

    def _cob(self, com: int) -> int | None:
        cob = struct.unpack('<I', self.node.get_data(com, 1))[0]
        return None if cob & 0x80000000 else cob & 0x7FF

    def _configure_pdos(self) -> None:
        """NMT start: take the PDO mappings the master wrote; subscribe the RPDOs."""
        for cob in list(self._rpdo):
            self.network.unsubscribe(cob, self._on_rpdo)
        self._rpdo.clear()
        for n in range(4):
            cob = self._cob(0x1400 + n)
            if cob is not None:
                self._rpdo[cob] = self._mapping(0x1600, n)
                self.network.subscribe(cob, self._on_rpdo)
        self._tpdo = [(cob, self._mapping(0x1A00, n)) for n in range(4)
                      if (cob := self._cob(0x1800 + n)) is not None]
        self.report(f'drive {self.joint.node_id}: operational, {len(self._rpdo)} RPDO(s), '
                    f'{len(self._tpdo)} TPDO(s)')

    def _on_rpdo(self, can_id: int, data: bytes, timestamp: float) -> None:
        with self.lock:
            self._pending[can_id] = bytes(data)

    def position(self) -> int:
        """0x6064: the encoder count at the joint's angle."""
        return self.joint.counts(self.q, self.zero)

    def velocity(self) -> int:
        """0x606C: the drive's velocity estimate."""
        return self.joint.velocity_raw(self.dq)

    # --- the cycle ----------------------------------------------------------------------------
    def on_sync(self) -> None:
        """
        A SYNC: latch the RPDOs, check the watchdogs, send the TPDOs of the state sampled now.

        The caller has set :attr:`q` and :attr:`dq` to the joint's state at this SYNC; after
        this, :meth:`joint_torque` is the torque over the next period.
        """
        now = time.monotonic()
        self._last_sync = now
        if self.node.nmt.state != 'OPERATIONAL':
            return
        with self.lock:
            pending, self._pending = self._pending, {}
        for cob, data in pending.items():
            values = self._decode(self._rpdo.get(cob, []), data)
            if c.CONTROLWORD in values and values[c.CONTROLWORD] != self.controlword:
                self._controlword(values[c.CONTROLWORD])
            if c.TARGET_TORQUE in values:
                self.target = values[c.TARGET_TORQUE]
        self._check_master(now)
        with self.lock:
            if self.state == c.QUICK_STOP_ACTIVE:
                self.state = c.SWITCH_ON_DISABLED  # option code 2, a zero-length ramp
            limit = self._max_torque
            self.applied = max(-limit, min(limit, self.target)) \
                if self.state == c.OPERATION_ENABLED else 0
        for cob, mapping in self._tpdo:
            self.network.send_message(cob, self._encode(mapping))

    def check_sync(self) -> bool:
        """Between SYNCs: True when the SYNC watchdog ran out (the drive stopped itself)."""
        now = time.monotonic()
        self._check_master(now)
        if self._last_sync is None or now - self._last_sync <= self.sync_watchdog:
            return False
        with self.lock:
            if self.state == c.QUICK_STOP_ACTIVE:
                self.state = c.SWITCH_ON_DISABLED  # the zero-length ramp is over
            elif self.state == c.OPERATION_ENABLED:
                self._stop(0x8700, f'no SYNC for {(now - self._last_sync) * 1e3:.1f} ms',
                           now - self._last_sync)
        return True

    def _check_master(self, now: float) -> None:
        limit = self._consumer
        if limit is None or self._last_master_hb is None:
            return
        if now - self._last_master_hb > limit and self.state == c.OPERATION_ENABLED:
            self._stop(0x8130, f"the master's heartbeat missing for "
                       f'{(now - self._last_master_hb) * 1e3:.1f} ms (consumer time '
                       f'{limit * 1e3:.0f} ms)', now - self._last_master_hb)

    def _stop(self, code: int, why: str, silence: float = 0.0) -> None:
        """
        Quick stop (torque zero at once), then SWITCH ON DISABLED; EMCY ``code``.

        :param silence: s the drive waited (the SYNC or the heartbeat missing): in the EMCY's
            manufacturer-specific bytes, as UNSIGNED32 microseconds.
        """
        self.state = c.QUICK_STOP_ACTIVE
        self.target = self.applied = 0
        self.error_code = code
        self.node.emcy.send(code, 0x11, struct.pack('<I', int(silence * 1e6)) + b'\0')
        self.report(f'drive {self.joint.node_id}: quick stop: {why} (EMCY 0x{code:04X})')

    def joint_torque(self) -> float:
        """N.m at the joint over the current period (zero unless OPERATION ENABLED)."""
        return self.joint.torque(self.applied)

    def _decode(self, mapping: list[tuple[int, int, str]], data: bytes) -> dict[int, int]:
        fmt = '<' + ''.join(f for _, _, f in mapping)
        try:
            values = struct.unpack(fmt, data[:struct.calcsize(fmt)])
        except struct.error:
            return {}
        return {index: v for (index, _, _), v in zip(mapping, values)}

    def _encode(self, mapping: list[tuple[int, int, str]]) -> bytes:
        with self.lock:
            now = {c.STATUSWORD: c.statusword_of(self.state), c.POSITION_ACTUAL: self.position(),
                   c.VELOCITY_ACTUAL: self.velocity(), c.TORQUE_ACTUAL: self.applied,
                   c.ERROR_CODE: self.error_code, c.MODES_DISPLAY: self.mode}
        return struct.pack('<' + ''.join(f for _, _, f in mapping),
                           *[now.get(index, 0) for index, _, _ in mapping])

    # --- faults on demand ---------------------------------------------------------------------
    def inject(self, kind: str, code: int = 0x2310) -> None:
        """
        Inject a fault now.

        :param kind: ``emcy`` (FAULT with ``code``), ``following`` (EMCY 0x8611, FAULT) or
            ``heartbeat`` (the drive's heartbeat stops; it otherwise goes on).
        """
        if kind == 'heartbeat':
            self.heartbeat_silenced = True
            self.node.nmt.stop_heartbeat()
            self.report(f'drive {self.joint.node_id}: heartbeat stopped (fault injected)')
            return
        code = 0x8611 if kind == 'following' else code
        with self.lock:
            self.state = c.FAULT
            self.target = self.applied = 0
            self.error_code = code
        self.node.emcy.send(code, 0x01)
        self.report(f'drive {self.joint.node_id}: FAULT, EMCY 0x{code:04X} '
                    f'({c.error_text(code)}) (fault injected)')
