"""
The hardware backend: the ring's frames from a serial port (pyserial), decoded and checked.

Frames (format in :mod:`ethd_ring_driver.serial_protocol`) are read every ``poll_period`` s
and published stamped with the time they were read; bad frames are counted, reported once a
second, never published.
"""

from __future__ import annotations

from ethd_device.errors import ConfigError
from ethd_ring_driver.backend import Publish
from ethd_ring_driver.serial_protocol import Frame, FrameDecoder
from ethd_ros.params import NodeParams, Param

PARAMS = [
    Param('port', '/dev/ttyACM0', 'serial backend: device path or pyserial URL', read_only=True),
    Param('baud', 1000000, 'serial backend: baud rate', lo=1200, hi=20000000, read_only=True),
    Param('poll_period', 0.001, 's, serial backend: how often the port is read', lo=0.0001,
          hi=0.1, read_only=True),
]


class SerialRing:
    """A serial port delivering :mod:`ethd_ring_driver.serial_protocol` frames."""

    def __init__(self, port: str, baud: int, sensors: int) -> None:
        """
        Open ``port`` (a device path or a pyserial URL) without blocking reads.

        :raises ConfigError: the port cannot be opened.
        """
        import serial
        try:
            self.port = serial.serial_for_url(port, baudrate=baud, timeout=0)
        except (serial.SerialException, ValueError) as exc:
            raise ConfigError(f"serial port '{port}': {exc}") from None
        self.decoder = FrameDecoder(sensors)

    def poll(self) -> list[Frame]:
        """Frames completed by whatever bytes have arrived (never blocks)."""
        import serial
        try:
            data = self.port.read(max(self.port.in_waiting, 1))
        except (serial.SerialException, OSError) as exc:
            raise ConfigError(f'serial port {self.port.port}: {exc}') from None
        return self.decoder.feed(data) if data else []

    def close(self) -> None:
        """Close the port."""
        self.port.close()


class SerialBackend:
    """The node side of :class:`SerialRing`: a poll timer and a once-a-second report."""

    def __init__(self, node: object, params: NodeParams, publish: Publish) -> None:
        """Open the port, start polling."""
        self.node = node
        self.publish = publish
        self.serial = SerialRing(params['port'], params['baud'], params['sensor_count'])
        self._reported = (0, 0, 0)
        node.create_timer(params['poll_period'], self._poll)
        node.create_timer(1.0, self._report)

    def _poll(self) -> None:
        for frame in self.serial.poll():
            self.publish(self.node.get_clock().now().nanoseconds, frame.counts)

    def _report(self) -> None:
        s = self.serial.decoder.stats
        now = (s.bad_crc, s.bad_length, s.garbage_bytes)
        if now != self._reported:
            self.node.get_logger().warning(
                f'serial: {s.frames} frames, {s.bad_crc} bad CRC, {s.bad_length} bad length, '
                f'{s.garbage_bytes} garbage bytes skipped, {s.lost} lost (seq gaps)')
            self._reported = now

    def close(self) -> None:
        """Close the port."""
        self.serial.close()
