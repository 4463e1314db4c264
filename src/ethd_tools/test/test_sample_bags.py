"""The sample bags in bags/: small, complete, on sim time, and their analysis gives the table."""

from pathlib import Path

import pytest

from ethd_bag.bag_read import bag_info
from ethd_sim.scenario import PAPER_SCENARIOS
from ethd_tools.cli import main

BAGS = Path(__file__).resolve().parents[3] / 'bags'


@pytest.mark.parametrize('name', PAPER_SCENARIOS)
def test_sample_bag_small_complete_lockstep(name):
    bag = BAGS / name / 'bag'
    size = sum(f.stat().st_size for f in bag.iterdir())
    assert size < 5e6, f'{bag}: {size / 1e6:.2f} MB'
    duration, topics = bag_info(bag)
    assert duration == pytest.approx(4.5, abs=1e-6)  # sim time: a lockstep recording
    for t in ('/ethd/proximity', '/ethd/finger', '/ethd/contact'):  # one each per scan
        assert topics[t][1] == 1351, t
    for t in ('/joint_states', '/ethd/joint_torques', '/ethd/controller_state',
              '/ethd/finger_truth', '/clock'):
        assert topics[t][1] == 4501, t


def test_analysis_reproduces_the_metrics_table(tmp_path, capsys):
    bags = [str(BAGS / n / 'bag') for n in PAPER_SCENARIOS]
    assert main(['analyze', *bags, '--out', str(tmp_path)]) == 0
    assert (tmp_path / 'metrics_table.md').read_text() == \
        (BAGS / 'metrics_table.md').read_text()


def test_markers_show_objects_ring_finger_and_forces():
    from rosbags.highlevel import AnyReader
    with AnyReader([BAGS / 'fig12_smooth' / 'bag']) as r:
        conns = [c for c in r.connections if c.topic == '/ethd/markers']
        arrays = [r.deserialize(raw, c.msgtype) for c, _, raw in r.messages(connections=conns)]
    # 30 Hz of sim time over 4.5 s, each drawn at the first finger state (300 Hz) due
    assert 120 <= len(arrays) <= 140
    seen = {m.ns for a in arrays for m in a.markers if m.ns}
    assert seen == {'objects', 'ring', 'finger', 'forces'}
    wall = next(m for a in arrays for m in a.markers if m.ns == 'objects')
    assert wall.text == 'wall' and wall.header.frame_id == 'base'
    # the slab behind x = 15 mm, 30 mm deep, centred on the boundary point nearest the ring
    assert wall.pose.position.x == pytest.approx(0.015 + 0.03 / 2)
    assert wall.scale.x == pytest.approx(0.03) and abs(wall.pose.position.y - 0.42) < 0.05
