"""
The ring's serial frame format, encoder and resynchronising decoder (pure Python).

One frame per scan, little-endian::

    offset  size  field
    0       2     sync: 0xA5 0x5A
    2       1     n: number of sensors (1..64; the ring has 16)
    3       2     seq: uint16 scan counter (wraps)
    5       2n    counts: n x uint16 raw proximity counts
    5+2n    2     crc: CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of bytes 2 .. 5+2n-1

The decoder scans for the sync word, checks n and the CRC, and on any failure drops one byte
and searches again, so garbage on the line costs only the frames it overlaps. Bytes skipped and
frames with a bad CRC are counted; bad frames are never returned.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import NamedTuple

SYNC = b'\xa5\x5a'
MAX_SENSORS = 64


def crc16_ccitt(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE."""
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


class Frame(NamedTuple):
    """One decoded scan."""

    seq: int                # uint16 as sent
    counts: tuple[int, ...]


def encode_frame(seq: int, counts: list[int] | tuple[int, ...]) -> bytes:
    """Bytes of one frame (what the ring's microcontroller sends)."""
    n = len(counts)
    if not 1 <= n <= MAX_SENSORS:
        raise ValueError(f'a frame holds 1..{MAX_SENSORS} sensors, got {n}')
    body = struct.pack(f'<BH{n}H', n, seq & 0xFFFF, *counts)
    return SYNC + body + struct.pack('<H', crc16_ccitt(body))


@dataclass
class DecoderStats:
    """What the decoder has seen."""

    frames: int = 0
    bad_crc: int = 0
    bad_length: int = 0
    garbage_bytes: int = 0
    lost: int = 0           # frames missing according to seq gaps


class FrameDecoder:
    """Feed bytes as they come; get complete, checked frames back."""

    def __init__(self, expected_sensors: int | None = None) -> None:
        """:param expected_sensors: when set, frames with another sensor count are bad."""
        self.expected = expected_sensors
        self.stats = DecoderStats()
        self._buf = bytearray()
        self._last_seq: int | None = None

    def _skip(self, n: int) -> None:
        self.stats.garbage_bytes += n
        del self._buf[:n]

    def feed(self, data: bytes) -> list[Frame]:
        """Decode what ``data`` completes."""
        self._buf.extend(data)
        out: list[Frame] = []
        buf = self._buf
        while True:
            i = buf.find(SYNC)
            if i < 0:
                keep = 1 if buf.endswith(SYNC[:1]) else 0
                self._skip(len(buf) - keep)
                return out
            if i:
                self._skip(i)
            if len(buf) < 3:
                return out
            n = buf[2]
            if not 1 <= n <= MAX_SENSORS or (self.expected and n != self.expected):
                self.stats.bad_length += 1
                self._skip(1)
                continue
            size = 2 + 1 + 2 + 2 * n + 2
            if len(buf) < size:
                return out
            body = bytes(buf[2:size - 2])
            (crc,) = struct.unpack_from('<H', buf, size - 2)
            if crc != crc16_ccitt(body):
                self.stats.bad_crc += 1
                self._skip(1)
                continue
            seq, *counts = struct.unpack_from(f'<H{n}H', body, 1)
            if self._last_seq is not None:
                self.stats.lost += (seq - self._last_seq - 1) & 0xFFFF
            self._last_seq = seq
            self.stats.frames += 1
            out.append(Frame(seq, tuple(counts)))
            del buf[:size]
