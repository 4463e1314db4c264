"""The device file: conversions, validation with ranges, the bundled emulated device."""

import copy
import math

from ethd_drive.device_file import (
    bundled_device_file,
    device_from_dict,
    load_device_file,
)
import pytest
import yaml

from ethd_device.errors import ConfigError


def _data():
    return yaml.safe_load(bundled_device_file().read_text())


def test_bundled_device_is_calibrated_and_converts_both_ways():
    dev = load_device_file()
    assert dev.calibrated and dev.interface == 'udp_loopback' and dev.sync_period == 0.001
    j1, j2 = dev.joints
    assert (j1.node_id, j2.node_id, j2.direction) == (1, 2, -1)
    # one count is 2 pi / (4000 x 10) rad at the joint
    assert math.isclose(j1.rad_per_count, 2 * math.pi / 40000)
    for j in dev.joints:
        for q in (0.4, 1.2, 2.8):
            n = j.counts(q, j.offset)
            assert abs(j.angle(n) - q) <= j.rad_per_count / 2
        assert j.velocity(j.velocity_raw(3.0)) == pytest.approx(3.0, abs=j.rad_per_count * 2)
        # 1 N.m at the joint: 0.1 N.m at the motor, 1003 thousandths of the 99.66 mN.m rated
        assert abs(j.per_mille(1.0)) == 1003 and j.torque(j.per_mille(1.0)) == \
            pytest.approx(1.0, abs=0.001)
    assert j2.per_mille(1.0) == -j1.per_mille(1.0)
    assert j1.max_torque_per_mille() == 4013


@pytest.mark.parametrize('path, value, words', [
    (('sync_period',), 0.1, 'sync_period: 0.1 is outside [0.0005, 0.01]'),
    (('joints', 'joint1', 'node_id'), 0, 'joints.joint1.node_id: 0 is outside [1, 127]'),
    (('joints', 'joint2', 'node_id'), 1, 'must differ'),
    (('joints', 'joint1', 'direction'), 2, 'direction: expected 1 or -1'),
    (('joints', 'joint1', 'gear_ratio'), float('nan'), 'gear_ratio: must be finite'),
    (('joints', 'joint1', 'joint_limits'), [2.0, 1.0], 'expected lo < hi'),
    (('joints', 'joint1', 'torque_limit'), 90.0, 'more than the drive can be told'),
    (('joints', 'joint1', 'velocity_unit'), 'rad', 'velocity_unit: expected one of'),
    (('joints', 'joint1', 'eds'), 'missing.eds', 'no EDS file'),
    (('heartbeat', 'consumer'), 0.005, 'heartbeat.consumer: 0.005 is outside'),
    (('torque_timeout',), 0.0015, 'torque_timeout: 0.0015 is outside'),
    (('bus', 'speed'), 1, 'bus: unknown key(s) speed'),
    (('joints', 'joint1', 'counts_per_rev'), 4000.5, 'expected an integer'),
])
def test_bad_values_are_refused_by_name(path, value, words):
    data = _data()
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ConfigError, match='.*' + words.replace('(', r'\(').replace(
            ')', r'\)').replace('[', r'\[').replace(']', r'\]')):
        device_from_dict(data, bundled_device_file())


def test_missing_joint_and_missing_key():
    data = _data()
    del data['joints']['joint2']
    with pytest.raises(ConfigError, match='joints: missing joint2'):
        device_from_dict(data)
    data = _data()
    del data['joints']['joint1']['gear_ratio']
    with pytest.raises(ConfigError, match='joints.joint1: missing gear_ratio'):
        device_from_dict(data)


def test_uncalibrated_gives_no_angle(tmp_path):
    data = _data()
    data['joints']['joint1']['offset'] = None
    dev = device_from_dict(copy.deepcopy(data))
    assert not dev.calibrated and math.isnan(dev.joints[0].angle(100))
    f = tmp_path / 'dev.yaml'
    f.write_text('joints: [1, 2')
    with pytest.raises(ConfigError, match='not valid YAML'):
        load_device_file(f)
    with pytest.raises(ConfigError, match='No such file'):
        load_device_file(tmp_path / 'none.yaml')
