"""Bags of the headless runner: every topic, readable, and clear errors on bad input."""

import shutil

import pytest

from ethd_bag.bag_read import BagError, bag_topics, read_recording
from ethd_bag.schema import TOPICS, resolve
from ethd_tools.cli import main


def test_bag_has_every_topic_at_its_rate(paper_runs):
    out, _ = paper_runs
    topics = bag_topics(out / 'fig09_switch' / 'bag')
    types = {resolve(t.name): t.msgtype for t in TOPICS}
    assert set(topics) == set(types)
    for topic, (typ, count) in topics.items():
        assert typ == types[topic]
        # the scans, and the finger states and contacts made of them (one each), at 300 Hz
        per_scan = ('/ethd/proximity', '/ethd/finger', '/ethd/contact')
        expected = 1351 if topic in per_scan else 4501
        assert abs(count - expected) <= 1, topic


def test_missing_bag_is_one_line_error(tmp_path, capsys):
    assert main(['analyze', str(tmp_path / 'nope')]) == 2
    err = capsys.readouterr().err
    assert 'no such bag' in err and len(err.strip().splitlines()) == 1


def test_corrupted_bag_is_one_line_error(paper_runs, tmp_path, capsys):
    out, _ = paper_runs
    bag = tmp_path / 'bad'
    shutil.copytree(out / 'fig09_switch' / 'bag', bag)
    for f in bag.glob('*.mcap'):
        data = f.read_bytes()
        f.write_bytes(data[: len(data) // 3])
    assert main(['analyze', str(bag), '--out', str(tmp_path / 'a')]) == 2
    err = capsys.readouterr().err
    assert 'error' in err and len(err.strip().splitlines()) == 1


def test_bag_without_needed_topics(tmp_path):
    from rosbags.rosbag2 import Writer

    from ethd_bag.typestore import typestore
    path = tmp_path / 'empty'
    with Writer(path, version=9) as w:
        w.add_connection('/other', 'std_msgs/msg/String', typestore=typestore())
    with pytest.raises(BagError, match='lacks topic'):
        read_recording(path)


def test_analyze_reproduces_metrics(paper_runs, tmp_path):
    out, runs = paper_runs
    bags = [str(out / n / 'bag') for n in runs]
    assert main(['analyze', *bags, '--out', str(tmp_path)]) == 0
    import json
    for n, (m, _) in runs.items():
        again = json.loads((tmp_path / n / 'metrics.json').read_text())
        assert again['touch_cycles_before_steady'] == m['touch_cycles_before_steady']
        assert again['fe_peak_n'] == pytest.approx(m['fe_peak_n'])
