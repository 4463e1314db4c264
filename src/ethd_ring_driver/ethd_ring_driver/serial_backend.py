"""The hardware backend: the ring's frames from a serial port (pyserial), decoded and checked."""

from __future__ import annotations

from ethd_device.errors import ConfigError
from ethd_ring_driver.serial_protocol import Frame, FrameDecoder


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
