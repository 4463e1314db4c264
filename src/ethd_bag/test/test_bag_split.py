"""The split-file bag writer: one rosbag2 bag of several files; finished splits survive a kill."""

import shutil

import numpy as np
from rosbags.highlevel import AnyReader

from ethd_bag.bag_split import SplitBagWriter
from ethd_bag.typestore import typestore


def _scan(ts, seq):
    m = ts.types
    stamp = m['builtin_interfaces/msg/Time'](sec=seq // 1000, nanosec=(seq % 1000) * 1_000_000)
    msg = m['ethd_msgs/msg/ProximityScan'](
        header=m['std_msgs/msg/Header'](stamp=stamp, frame_id='ring'), seq=seq,
        counts=np.full(16, seq % 60000, np.uint16), angles=np.zeros(16), ring_radius=0.012)
    return ts.serialize_cdr(msg, 'ethd_msgs/msg/ProximityScan')


def _read(path):
    with AnyReader([path]) as r:  # no typestore given: definitions come from the bag
        return [r.deserialize(raw, c.msgtype).seq for c, _, raw in r.messages()]


def test_split_by_duration_gives_one_bag_of_many_files(tmp_path):
    ts = typestore()
    w = SplitBagWriter(tmp_path / 'bag', ts, 'mcap', max_duration=1.0)
    w.add_topic('/ethd/proximity', 'ethd_msgs/msg/ProximityScan')
    for k in range(3500):  # 3.5 s at 1 kHz
        w.write('/ethd/proximity', k * 1_000_000, _scan(ts, k))
    w.close()
    files = sorted(p.name for p in (tmp_path / 'bag').glob('*.mcap'))
    assert files == ['bag_0.mcap', 'bag_1.mcap', 'bag_2.mcap', 'bag_3.mcap']
    assert _read(tmp_path / 'bag') == list(range(3500))


def test_finished_splits_survive_an_unclosed_writer(tmp_path):
    ts = typestore()
    w = SplitBagWriter(tmp_path / 'bag', ts, 'sqlite3', max_duration=1.0)
    w.add_topic('/ethd/proximity', 'ethd_msgs/msg/ProximityScan')
    for k in range(2500):
        w.write('/ethd/proximity', k * 1_000_000, _scan(ts, k))
    # no close(): what a SIGKILL leaves; copy the directory as it is on disk
    shutil.copytree(tmp_path / 'bag', tmp_path / 'killed')
    seqs = _read(tmp_path / 'killed')
    assert seqs == list(range(2000))  # the two finished 1 s files, nothing else lost
