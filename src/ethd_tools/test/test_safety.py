"""
Safety of the tools on bad names and foreign data.

- a scenario name is a plain name: ``--set name=../x`` or ``name=/some/dir`` is refused, and no
  command removes anything it did not create under its ``--out``;
- ``ethd analyze`` writes under ``--out`` only, whatever a bag's metadata says;
- foreign messages (a scan of 12 sensors among scans of 16, a short joint state, another type on
  a topic) are skipped and reported, never a traceback;
- foreign ``seq`` values do not corrupt the recorder's missed counts.
"""

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Writer

from ethd_analysis.rundir import MARKER, fresh_run_dir
from ethd_bag.bag_read import load_messages, read_recording
from ethd_bag.bag_write import write_bag
from ethd_bag.typestore import typestore
from ethd_bringup.graph_run import prepare
from ethd_device.errors import ConfigError, EthdError
from ethd_tools.cli import main
from ethd_tools.recorder import SeqTracker

SHORT = ['--set', 'duration=0.05']


@pytest.fixture
def victim(tmp_path):
    d = tmp_path / 'victim'
    d.mkdir()
    (d / 'keep.txt').write_text('not yours')
    return d


@pytest.mark.parametrize('name', ['../victim', '{victim}', '.', '..', 'a/b', 'a b'])
def test_experiment_refuses_a_path_as_scenario_name(tmp_path, victim, capsys, name):
    name = name.format(victim=victim)
    out = tmp_path / 'out'
    assert main(['experiment', '--headless', 'fig09_switch', '--set', f'name={name}', *SHORT,
                 '--out', str(out)]) == 2
    err = capsys.readouterr().err
    assert 'plain name' in err and len(err.strip().splitlines()) == 1
    assert (victim / 'keep.txt').read_text() == 'not yours'


def test_up_refuses_a_path_as_scenario_name(tmp_path, victim):
    for name in ('../victim', str(victim)):
        with pytest.raises(ConfigError, match='plain name'):
            prepare('fig09_switch', tmp_path / 'out', 'lockstep', [f'name={name}'])
    assert (victim / 'keep.txt').read_text() == 'not yours'


def test_only_a_run_directory_made_by_the_tools_is_replaced(tmp_path, capsys):
    out = tmp_path / 'out'
    mine = out / 'fig09_switch'
    mine.mkdir(parents=True)
    (mine / 'notes.txt').write_text('mine')
    assert main(['experiment', '--headless', 'fig09_switch', *SHORT, '--out', str(out)]) == 2
    assert 'not made by ethd' in capsys.readouterr().err
    assert (mine / 'notes.txt').read_text() == 'mine'
    # a run directory the tools made is replaced by the next run of the same name
    d = fresh_run_dir(out, 'again')
    (d / 'old.txt').write_text('old')
    assert main(['experiment', '--headless', 'fig09_switch', '--set', 'name=again', *SHORT,
                 '--out', str(out)]) == 0
    assert (d / MARKER).is_file() and (d / 'metrics.json').is_file()
    assert not (d / 'old.txt').exists()
    (tmp_path / 'link').symlink_to(mine)
    with pytest.raises(EthdError, match='not a run directory'):
        fresh_run_dir(tmp_path, 'link')
    assert (mine / 'notes.txt').read_text() == 'mine'


@pytest.fixture(scope='module')
def short_log():
    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    return run(load_scenario('fig09_switch', ['duration=0.5']))


def test_analyze_writes_under_out_whatever_the_metadata_says(short_log, tmp_path, capsys):
    data = dict(short_log.scenario.data, name='../escaped')
    bag = write_bag(short_log, tmp_path / 'run7' / 'bag', scenario=data)
    out = tmp_path / 'deep' / 'out'
    assert main(['analyze', str(bag), '--out', str(out)]) == 0
    assert 'not a plain name' in capsys.readouterr().err
    assert (out / 'run7' / 'metrics.json').is_file()
    assert not (tmp_path / 'deep' / 'escaped').exists()


def _with_foreign_messages(src: Path, dst: Path) -> None:
    """A copy of the bag ``src`` with foreign messages mixed in."""
    ts = typestore()
    msgs, types = load_messages(src)
    T = ts.types
    stamp = T['builtin_interfaces/msg/Time'](sec=0, nanosec=250_000_000)
    header = T['std_msgs/msg/Header'](stamp=stamp, frame_id='ring')
    odd_scan = T['ethd_msgs/msg/ProximityScan'](
        header=header, seq=7, counts=np.full(12, 900, np.uint16), angles=np.zeros(12),
        ring_radius=0.012)
    ragged_scan = T['ethd_msgs/msg/ProximityScan'](
        header=header, seq=8, counts=np.full(16, 900, np.uint16), angles=np.zeros(3),
        ring_radius=0.012)
    short_js = T['sensor_msgs/msg/JointState'](
        header=T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](
            sec=0, nanosec=250_500_000), frame_id='base'),
        name=['joint1'], position=np.zeros(1), velocity=np.zeros(1), effort=np.zeros(1))
    with Writer(dst, version=9) as w:
        conns = {t: w.add_connection(t, m, typestore=ts) for t, m in types.items()}
        other = w.add_connection('/ethd/contact', 'std_msgs/msg/String', typestore=ts)
        for i, (topic, t_ns, data) in enumerate(msgs):
            w.write(conns[topic], t_ns, data)
            if i == 100:
                w.write(conns['/ethd/proximity'], t_ns,
                        ts.serialize_cdr(odd_scan, 'ethd_msgs/msg/ProximityScan'))
                w.write(conns['/ethd/proximity'], t_ns,
                        ts.serialize_cdr(ragged_scan, 'ethd_msgs/msg/ProximityScan'))
                w.write(conns['/joint_states'], t_ns,
                        ts.serialize_cdr(short_js, 'sensor_msgs/msg/JointState'))
                w.write(other, t_ns, ts.serialize_cdr(T['std_msgs/msg/String'](data='hi'),
                                                      'std_msgs/msg/String'))


def test_foreign_messages_are_skipped_and_reported(short_log, tmp_path, capsys):
    clean = write_bag(short_log, tmp_path / 'clean', scenario=short_log.scenario.data)
    dirty = tmp_path / 'dirty'
    _with_foreign_messages(clean, dirty)
    rec, ref = read_recording(dirty), read_recording(clean)
    assert rec.skipped == {
        '/ethd/proximity': {'of 12 sensors among scans of 16': 1,
                            'with 16 counts but 3 angles': 1},
        '/joint_states': {'position[] shorter than 2': 1},
        '/ethd/contact': {'of type std_msgs/msg/String': 1}}
    assert np.array_equal(rec.scan_counts, ref.scan_counts)
    for c, v in ref.columns.items():
        assert np.array_equal(rec.columns[c], v, equal_nan=True), c
    assert main(['analyze', str(dirty), '--out', str(tmp_path / 'a')]) == 0
    err = capsys.readouterr().err
    assert '/ethd/proximity: skipped 2 message(s)' in err and 'Traceback' not in err


def test_seq_tracker_counts_gaps_not_foreign_values():
    s = SeqTracker()
    for q in (0, 1, 2, 5, 6):
        s.add(q)
    assert (s.missed, s.foreign) == (2, 0)
    for q in (3, 6, 1_000_000_007, 7, 2**32 - 1, 8):  # backwards, repeated, far ahead
        s.add(q)
    assert (s.missed, s.foreign) == (2, 4) and s.last == 8
    late = SeqTracker()
    late.add(3)  # three before the first
    assert late.missed == 3
    joined = SeqTracker()
    joined.add(5_000_000)  # joined a long run: its start is not counted as missed
    joined.add(5_000_001)
    assert (joined.missed, joined.foreign) == (0, 0)
