"""The serial frame protocol, and the serial backend reading a pseudo-terminal."""

import os
import random
import time

from ethd_ring_driver.serial_backend import SerialRing
from ethd_ring_driver.serial_protocol import FrameDecoder, crc16_ccitt, encode_frame


def test_crc16_ccitt_false_check_value():
    assert crc16_ccitt(b'123456789') == 0x29B1  # the standard check value


def test_round_trip_byte_by_byte():
    frames = [encode_frame(s, [s * 16 + i for i in range(16)]) for s in range(5)]
    dec = FrameDecoder(16)
    out = []
    for b in b''.join(frames):
        out += dec.feed(bytes([b]))
    assert [f.seq for f in out] == list(range(5))
    assert out[3].counts == tuple(48 + i for i in range(16))
    assert dec.stats.garbage_bytes == 0 and dec.stats.bad_crc == 0


def test_resynchronises_after_garbage_and_counts_bad_crc():
    good = [encode_frame(s, [1000 + s] * 16) for s in range(4)]
    bad = bytearray(encode_frame(99, [7] * 16))
    bad[10] ^= 0xFF  # corrupt a count: CRC fails
    rng = random.Random(3)
    garbage = bytes(rng.randrange(256) for _ in range(57)).replace(b'\xa5', b'\x00')
    stream = good[0] + garbage + good[1] + bytes(bad) + good[2] + b'\xa5\x5a\x07' + good[3]
    dec = FrameDecoder(16)
    out = dec.feed(stream)
    assert [f.seq for f in out] == [0, 1, 2, 3]
    assert all(f.counts == (1000 + f.seq,) * 16 for f in out)
    assert dec.stats.bad_crc == 1
    assert dec.stats.bad_length == 1
    assert dec.stats.garbage_bytes >= len(garbage)


def test_seq_gaps_counted_as_lost():
    dec = FrameDecoder(16)
    dec.feed(encode_frame(10, [1] * 16) + encode_frame(13, [1] * 16))
    assert dec.stats.lost == 2


def test_serial_backend_reads_a_pty_with_garbage_and_bad_frames():
    master, slave = os.openpty()
    ring = SerialRing(os.ttyname(slave), 1_000_000, 16)
    try:
        bad = bytearray(encode_frame(50, [5] * 16))
        bad[-1] ^= 0x01
        os.write(master, b'\x00garbage\xa5' + encode_frame(1, [300] * 16) + bytes(bad) +
                 encode_frame(2, list(range(16))))
        got = []
        end = time.monotonic() + 5.0
        while len(got) < 2 and time.monotonic() < end:
            got += ring.poll()
            time.sleep(0.01)
        assert [f.seq for f in got] == [1, 2]
        assert got[1].counts == tuple(range(16))
        assert ring.decoder.stats.bad_crc == 1
        assert ring.decoder.stats.garbage_bytes >= 8
    finally:
        ring.close()
        os.close(master)
        os.close(slave)
