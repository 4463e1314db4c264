"""The one schema: it matches the messages, and the headless log, writer and reader follow it."""

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Nodetype

from ethd_bag.bag_read import bag_custom, bag_topics, read_recording
from ethd_bag.bag_write import write_bag
from ethd_bag.schema import (
    BY_NAME,
    TOPICS,
    Enum,
    label_path,
    namespaces_of,
    normalise_namespace,
    parse_path,
    resolve,
    tick_columns,
    tick_labels,
)
from ethd_bag.typestore import typestore
from ethd_device.errors import ConfigError


def _field_type(ts, msgtype, path):
    _, fields = ts.fielddefs[msgtype]
    top, sub = parse_path(path)
    nodetype, detail = dict(fields)[top]
    if nodetype in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return detail[0][1][0]  # the element type (the field, or one element of it)
    if sub is None:
        return detail[0]
    sub_fields = dict(ts.fielddefs[detail][1])
    return sub_fields[sub][1][0]


def test_every_field_path_is_a_field_of_its_message():
    ts = typestore()
    for t in TOPICS:
        consts = {name for name, _, _ in ts.fielddefs[t.msgtype][0]}
        for col, path in t.columns.items():
            typ = _field_type(ts, t.msgtype, path)
            assert typ in ('float64', 'bool', 'uint8', 'uint16', 'uint32'), (t.name, col, typ)
        for col, spec in t.labels.items():
            typ = _field_type(ts, t.msgtype, label_path(spec))
            if isinstance(spec, Enum):
                assert typ == 'uint8' and set(spec.constants.values()) <= consts, (t.name, col)
            else:
                assert typ == 'string', (t.name, col)


def test_names_are_unique_and_relative():
    cols = [c for t in TOPICS for c in t.columns] + [c for t in TOPICS for c in t.labels]
    assert len(cols) == len(set(cols))
    assert all(not t.name.startswith('/') for t in TOPICS)
    assert {t.name for t in TOPICS} == {'joint_states', 'ethd/joint_torques', 'ethd/proximity',
                                        'ethd/finger', 'ethd/contact', 'ethd/controller_state',
                                        'ethd/finger_truth'}
    # the estimated finger has one name; what the metrics and figures read is there
    assert BY_NAME['ethd/finger'].columns['f_x'] == 'position_base.x'
    assert 'f_x' in BY_NAME['ethd/finger'].columns and not BY_NAME['ethd/finger'].per_tick
    for c in ('t', 'ctl_f_x', 'ring_x', 'true_x', 'true_radius', 'fe_x', 'ft_x', 'fc_x', 'c_px',
              'c_nx', 'c_d_fc', 'd_f', 'status', 'tau1', 'q1', 'dq1'):
        assert c in tick_columns(), c


def test_namespaces():
    assert normalise_namespace('') == normalise_namespace('/') == ''
    assert normalise_namespace('left') == normalise_namespace('/left/') == '/left'
    assert normalise_namespace('/a/b') == '/a/b'
    for bad in ('/le ft', '/1x', 'a//b', '/left/../x'):
        with pytest.raises(ConfigError):
            normalise_namespace(bad)
    assert resolve('ethd/finger') == '/ethd/finger'
    assert resolve('joint_states', '/left') == '/left/joint_states'
    assert resolve('/clock', '/left') == '/clock'
    assert namespaces_of(['/ethd/controller_state', '/clock']) == ['']
    assert namespaces_of(['/right/ethd/controller_state', '/left/ethd/controller_state',
                          '/left/ethd/finger']) == ['/left', '/right']


@pytest.fixture(scope='module')
def short_log():
    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    return run(load_scenario('fig09_switch', ['duration=0.3', 'estimator.method=circle_fit']))


def test_headless_logs_the_schema_columns(short_log):
    assert tuple(short_log.ticks) == tick_columns()
    assert tuple(short_log.labels) == tick_labels()
    n = len(short_log.ticks['t'])
    assert n == 301 and all(len(v) == n for v in short_log.labels.values())
    finger = short_log.streams['ethd/finger']
    assert set(finger.labels['f_method']) == {'circle_fit'}
    assert len(finger) == len(short_log.scan_t)      # one finger state per scan (lag 0)
    assert np.array_equal(finger.t, short_log.scan_t)
    contact = short_log.streams['ethd/contact']
    assert np.array_equal(contact.t, finger.t)        # one local model per finger state


@pytest.mark.parametrize('namespace', ['', '/left'])
def test_written_bag_reads_back_into_the_same_columns(short_log, tmp_path, namespace):
    bag = write_bag(short_log, tmp_path / 'bag', scenario=short_log.scenario.data,
                    namespace=namespace)
    topics = bag_topics(bag)
    assert set(topics) == {resolve(t.name, namespace) for t in TOPICS}
    assert bag_custom(bag)['ethd.namespace'] == (namespace or '/')
    rec = read_recording(bag)
    assert rec.namespace == namespace and not rec.skipped
    for c, v in short_log.ticks.items():
        if c == 't':
            assert np.allclose(rec.columns[c], v, rtol=0, atol=1e-9)
        else:
            assert np.array_equal(rec.columns[c], v, equal_nan=True), c
    assert rec.labels == short_log.labels
    assert np.array_equal(rec.scan_counts, short_log.scan_counts)
    assert np.array_equal(rec.angles, short_log.angles)
    for name, stream in short_log.streams.items():  # the 300 Hz streams, a row per message
        got = rec.streams[name]
        assert np.allclose(got.t, stream.t, rtol=0, atol=1e-9), name
        for c, v in stream.columns.items():
            assert np.array_equal(got.columns[c], v, equal_nan=True), (name, c)
        assert got.labels == stream.labels, name
    # the estimator method is stored as the message's constant
    with AnyReader([bag], default_typestore=typestore()) as r:
        conns = [c for c in r.connections if c.topic == resolve('ethd/finger', namespace)]
        msg = r.deserialize(next(r.messages(conns))[2], conns[0].msgtype)
    assert msg.method == typestore().types['ethd_msgs/msg/FingerState'].METHOD_CIRCLE_FIT
    assert msg.header.frame_id == 'base'


def test_rerun_columns_come_from_the_schema():
    from ethd_analysis.rerun import RERUN_COLUMNS
    assert set(RERUN_COLUMNS) == set(BY_NAME['ethd/controller_state'].columns)
