"""The sample bags in bags/: small, complete, on sim time, and their analysis gives the table."""

from pathlib import Path

import pytest

from ethd_sim.scenario import PAPER_SCENARIOS
from ethd_tools.bag_read import bag_info
from ethd_tools.cli import main

BAGS = Path(__file__).resolve().parents[3] / 'bags'


@pytest.mark.parametrize('name', PAPER_SCENARIOS)
def test_sample_bag_small_complete_lockstep(name):
    bag = BAGS / name / 'bag'
    size = sum(f.stat().st_size for f in bag.iterdir())
    assert size < 5e6, f'{bag}: {size / 1e6:.2f} MB'
    duration, topics = bag_info(bag)
    assert duration == pytest.approx(4.5, abs=1e-6)  # sim time: a lockstep recording
    assert topics['/ethd/proximity'][1] == 1351
    for t in ('/joint_states', '/ethd/joint_torques', '/ethd/finger', '/ethd/contact',
              '/ethd/controller_state', '/ethd/finger_truth', '/clock'):
        assert topics[t][1] == 4501, t


def test_analysis_reproduces_the_metrics_table(tmp_path, capsys):
    bags = [str(BAGS / n / 'bag') for n in PAPER_SCENARIOS]
    assert main(['analyze', *bags, '--out', str(tmp_path)]) == 0
    assert (tmp_path / 'metrics_table.md').read_text() == \
        (BAGS / 'metrics_table.md').read_text()
