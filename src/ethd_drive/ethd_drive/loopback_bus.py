"""
A CAN bus between processes of one machine: python-can's bus over IPv4 multicast on loopback.

Why not python-can's own ``udp_multicast``: it joins its group on ``INADDR_ANY`` and sends
without naming an interface, so the kernel routes the group by the routing table, through the
default route's interface (on a machine with a network, ``ip route get 239.74.163.2`` names
``eth0``): the frames leave the machine, and without a network it has nowhere to send. SocketCAN's
``vcan`` needs the kernel's vcan module, which many machines (containers, VMs) lack. This bus
pins both ends to the loopback interface (``IP_MULTICAST_IF`` and the group membership on
127.0.0.1, TTL 0): every process on the machine that opens the same group and port is on the
bus, and nothing leaves it. A frame is 18 bytes (sender token, id, flags, DLC, data); a bus
does not receive its own frames (a CAN controller does not either), which it tells by the
sender token. Timestamps are the receiver's clock (``time.time()``).

Like any UDP transport it can in principle drop or reorder a datagram; on loopback neither
was seen in the tests. It is a test bus: a real device uses a real interface (``socketcan``,
``pcan``, ...).
"""

from __future__ import annotations

import logging
import os
import select
import socket
import struct
import threading
import time
from typing import Any

import can
import canopen

log = logging.getLogger('ethd_drive.bus')

#: the default group and port of the emulated bus
GROUP = '239.74.163.2'
PORT = 43113
_FRAME = struct.Struct('<IIBB8s')
_EXT, _RTR, _ERR = 1, 2, 4


class LoopbackBus(can.BusABC):
    """python-can bus over IPv4 multicast pinned to the loopback interface."""

    def __init__(self, channel: Any = GROUP, port: int = PORT, **kwargs: Any) -> None:
        """
        Join ``channel`` (an IPv4 multicast group) on ``port``, on loopback only.

        :raises can.CanInitializationError: the socket cannot be set up.
        """
        self.channel_info = f'udp_loopback {channel}:{port}'
        self._token = struct.unpack('<I', os.urandom(4))[0]
        self._dest = (str(channel), int(port))
        lo = socket.inet_aton('127.0.0.1')
        try:
            group = socket.inet_aton(str(channel))
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
            sock.bind((str(channel), int(port)))
            sock.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, group + lo)
            sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, lo)
            sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
            sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        except OSError as exc:
            raise can.CanInitializationError(
                f'udp_loopback {channel}:{port}: {exc}') from None
        self._sock = sock
        super().__init__(channel=channel, **kwargs)

    def send_raw(self, can_id: int, data: bytes) -> None:
        """Send a standard data frame without building a :class:`can.Message`."""
        try:
            self._sock.sendto(_FRAME.pack(self._token, can_id, 0, len(data),
                                          bytes(data).ljust(8, b'\0')), self._dest)
        except OSError as exc:
            raise can.CanOperationError(f'udp_loopback: send failed: {exc}') from None

    def recv_raw(self, timeout: float) -> tuple[int, bytes] | None:
        """The next data frame of another bus as (id, data), or None after ``timeout`` s."""
        end = time.monotonic() + timeout
        while True:
            try:
                ready, _, _ = select.select([self._sock], [], [],
                                            max(0.0, end - time.monotonic()))
                if not ready:
                    return None
                raw = self._sock.recv(64)
            except (OSError, ValueError):  # closed under the reader
                return None
            if len(raw) != _FRAME.size:
                continue
            token, can_id, flags, dlc, data = _FRAME.unpack(raw)
            if token != self._token and not flags & (_RTR | _ERR):
                return can_id, data[:min(dlc, 8)]

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Send one frame to every other bus on the group."""
        flags = (_EXT if msg.is_extended_id else 0) | (_RTR if msg.is_remote_frame else 0) | \
            (_ERR if msg.is_error_frame else 0)
        data = bytes(msg.data)
        try:
            self._sock.sendto(_FRAME.pack(self._token, msg.arbitration_id, flags, msg.dlc,
                                          data.ljust(8, b'\0')), self._dest)
        except OSError as exc:
            raise can.CanOperationError(f'udp_loopback: send failed: {exc}') from None

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        end = None if timeout is None else time.monotonic() + timeout
        while True:
            wait = None if end is None else max(0.0, end - time.monotonic())
            try:
                ready, _, _ = select.select([self._sock], [], [], wait)
            except (OSError, ValueError) as exc:  # closed under a reader
                raise can.CanOperationError(f'udp_loopback: {exc}') from None
            if not ready:
                return None, False
            try:
                raw = self._sock.recv(64)
            except OSError as exc:
                raise can.CanOperationError(f'udp_loopback: {exc}') from None
            if len(raw) != _FRAME.size:
                continue
            token, can_id, flags, dlc, data = _FRAME.unpack(raw)
            if token == self._token:
                continue  # our own frame, looped back
            dlc = min(dlc, 8)
            return can.Message(timestamp=time.time(), arbitration_id=can_id,
                               is_extended_id=bool(flags & _EXT),
                               is_remote_frame=bool(flags & _RTR),
                               is_error_frame=bool(flags & _ERR), dlc=dlc,
                               data=data[:dlc], channel=self.channel_info), False

    def fileno(self) -> int:
        """The socket (python-can's Notifier may select on it)."""
        return self._sock.fileno()

    def shutdown(self) -> None:
        """Close the socket."""
        super().shutdown()
        self._sock.close()


class FastNetwork(canopen.Network):
    """
    canopen's Network on a :class:`LoopbackBus` without python-can's per-frame objects.

    A reader thread of its own hands each frame's id and data straight to canopen's dispatch
    (:meth:`canopen.Network.notify`) and :meth:`send_message` packs the frame itself: no
    :class:`can.Message` and no Notifier per frame (about 20 us a frame less, at seven
    frames a millisecond). On another bus it is canopen's Network as it is.
    """

    def connect(self, *args: Any, **kwargs: Any) -> canopen.Network:
        """Start the reader (a LoopbackBus), else canopen's Notifier."""
        if not isinstance(self.bus, LoopbackBus):
            return super().connect(*args, **kwargs)
        self._running = True
        self._reader = threading.Thread(target=self._read, name='ethd_can_rx', daemon=True)
        self._reader.start()
        return self

    def _read(self) -> None:
        bus = self.bus
        while self._running:
            got = bus.recv_raw(0.1)
            if got is not None:
                try:
                    self.notify(got[0], bytearray(got[1]), time.time())
                except Exception as exc:  # noqa: BLE001 - as canopen's listener: log, go on
                    log.error('udp_loopback: a callback failed: %s', exc)

    def send_message(self, can_id: int, data: bytes, remote: bool = False) -> None:
        """Send a frame (thread-safe: one datagram per frame)."""
        if isinstance(self.bus, LoopbackBus) and not remote:
            self.bus.send_raw(can_id, bytes(data))
        else:
            super().send_message(can_id, data, remote)

    def disconnect(self) -> None:
        """Stop the reader, close the bus."""
        if not isinstance(self.bus, LoopbackBus):
            super().disconnect()
            return
        self._running = False
        for node in self.nodes.values():
            if hasattr(node, 'pdo'):
                node.pdo.stop()
        self._reader.join(1.0)
        self.bus.shutdown()
        self.bus = None


def open_bus(interface: str, channel: str, port: int = PORT, bitrate: int = 1_000_000
             ) -> can.BusABC:
    """
    The bus a device file names: :class:`LoopbackBus` for ``udp_loopback``, else python-can's.

    :raises can.CanError: the interface cannot be opened.
    """
    if interface == 'udp_loopback':
        return LoopbackBus(channel, port)
    return can.Bus(interface=interface, channel=channel, bitrate=bitrate)
