"""Scenario files and --set overrides."""

import re

import pytest
import yaml

from ethd_device.errors import ConfigError
from ethd_sim.scenario import (
    MAX_FILE_BYTES,
    PAPER_SCENARIOS,
    find_scenario,
    load_scenario,
    scenario_from_dict,
)

FIG09 = find_scenario('fig09_switch')


@pytest.mark.parametrize('name', PAPER_SCENARIOS)
def test_bundled_scenarios_load(name):
    s = load_scenario(name)
    assert s.name == name
    assert s.duration == 4.5


def test_overrides_apply():
    s = load_scenario('fig09_switch', ['controller.mode=smooth', 'finger.radius=0.009',
                                       'duration=2'])
    assert s.controller.mode == 'smooth'
    assert s.finger.radius == 0.009
    assert s.duration == 2.0
    d = load_scenario('fig09_switch', ['delay.torque=0.006', 'delay.drop=0.05']).delay
    assert (d.torque, d.jitter, d.drop, d.sensing) == (0.006, 0.0, 0.05, 0.0)
    assert load_scenario('fig09_switch').delay.torque == 0.0  # no delay unless set


@pytest.mark.parametrize('override,match', [
    ('controller.bogus=1', 'controller.bogus'),
    ('nothing=1', 'nothing'),
    ('controller.mode=fast', 'control_mode'),
    ('finger.radius=abc', 'finger.radius'),
    ('controller.k_t=[1]', 'controller.k_t'),
    ('duration=-1', 'duration'),
    ('noequals', 'key=value'),
    ('delay.bogus=1', 'delay.bogus'),
    ('delay.drop=often', 'delay.drop'),
])
def test_bad_override_names_the_key(override, match):
    with pytest.raises(ConfigError, match=match):
        load_scenario('fig09_switch', [override])


def test_unknown_scenario_lists_bundled():
    with pytest.raises(ConfigError, match='fig12_smooth'):
        load_scenario('nope')


BAD_OVERRIDES = [
    'duration=0', 'duration=1e9', 'seed=-1', 'seed=1.5', 'seed=99999999999',
    'physics.dt=0', 'physics.dt=-0.001', 'physics.dt=10', 'physics.substeps=0',
    'physics.substeps=1.5', 'physics.substeps=100000', 'physics.velocity_filter_hz=0',
    'physics.contact_stiffness=0', 'physics.contact_damping=-1', 'physics.ring_radius=0',
    'physics.ring_radius=1', 'finger.mass=0', 'finger.mass=-1', 'finger.stiffness=-5',
    'finger.damping=-1', 'finger.radius=0.02', 'finger.radius=0', 'estimator.accel_std=-1',
    'estimator.accel_std=0', 'estimator.meas_std=0', 'estimator.dt=0', 'estimator.min_sensors=2',
    'estimator.min_sensors=100', 'estimator.min_sensors=5.5', 'estimator.ring_radius=0',
    'estimator.calibration=3', 'estimator.calibration.gain=-1', 'estimator.sensor_count=2',
    'estimator.sensor_count=1000', 'controller.dt=0',
    'controller.torque_limit=50', 'controller.dx_filter_hz=0', 'controller.ring_radius=0.5',
    'controller.finger_radius=0.05', 'controller.stale_timeout=0', 'controller.k_t=[1e9, 1]',
    'controller.alpha=0', 'controller.beta_floor=2',
    'delay.torque=-0.001', 'delay.torque=1', 'delay.jitter=-1', 'delay.drop=1.5',
    'delay.drop=-0.1', 'delay.sensing=0.6',
]


@pytest.mark.parametrize('override', BAD_OVERRIDES)
def test_every_key_has_a_checked_range(override):
    key = override.split('=')[0]
    with pytest.raises(ConfigError, match=re.escape(key)):
        load_scenario('fig09_switch', [override])


@pytest.mark.parametrize('name', PAPER_SCENARIOS)
def test_paper_scenarios_within_the_ranges(name):
    load_scenario(name)  # every bundled value passes its range


@pytest.mark.parametrize('name', ['../evil', 'a/b', '.', '..', '', 'x y', 'a\\\\b', 7, [1]])
def test_names_must_be_plain(name):
    data = yaml.safe_load(FIG09.read_text())
    data['name'] = name
    with pytest.raises(ConfigError, match='name'):
        scenario_from_dict(data)


def test_null_name_counts_as_missing(tmp_path):
    data = yaml.safe_load(FIG09.read_text())
    data['name'] = None
    assert scenario_from_dict(data).name == 'scenario'
    path = tmp_path / 'my_run.yaml'
    path.write_text(FIG09.read_text().replace('name: fig09_switch', 'name:'))
    assert load_scenario(str(path)).name == 'my_run'


def test_plain_names_accepted():
    data = yaml.safe_load(FIG09.read_text())
    data['name'] = 'sweep_R-9.0mm'
    assert scenario_from_dict(data).name == 'sweep_R-9.0mm'


def test_oversized_file_refused_before_parsing(tmp_path):
    path = tmp_path / 'big.yaml'
    path.write_text('name: big\n' + '#' * (MAX_FILE_BYTES + 1) + '\n')
    with pytest.raises(ConfigError, match='larger than'):
        load_scenario(str(path))


def test_alias_bomb_refused(tmp_path):
    lines = ['a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]']
    for i in range(1, 9):
        prev = f'*a{i - 1}'
        lines.append(f'a{i}: &a{i} [{", ".join([prev] * 10)}]')
    path = tmp_path / 'bomb.yaml'
    path.write_text('\n'.join(lines) + '\n')
    with pytest.raises(ConfigError, match='values'):
        load_scenario(str(path))


def test_deep_nesting_refused(tmp_path):
    path = tmp_path / 'deep.yaml'
    path.write_text('description: ' + '[' * 100_000 + ']' * 100_000 + '\n')
    with pytest.raises(ConfigError):
        load_scenario(str(path))


@pytest.mark.parametrize('text', ['- 1\n- 2\n', 'name: [unclosed\n', '\x00\x01'])
def test_malformed_files_give_config_errors(tmp_path, text):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ConfigError):
        load_scenario(str(path))


def _looped(traj: list) -> dict:
    data = yaml.safe_load(FIG09.read_text())
    data.update(loop=True, trajectory=traj)
    return data


def test_loop_needs_a_closed_trajectory_and_repeats_it():
    from ethd_sim.trajectory import LoopedTrajectory
    s = scenario_from_dict(_looped([[0.0, -0.03, 0.42], [1.0, 0.0, 0.42], [2.0, -0.03, 0.42]]))
    assert s.loop is True
    assert load_scenario('fig09_switch').loop is False
    looped = LoopedTrajectory(s.trajectory, 2.5)
    assert looped.at(0.7) == s.trajectory.at(0.7)
    assert looped.at(2.5 + 0.7) == pytest.approx(s.trajectory.at(0.7))
    with pytest.raises(ConfigError, match='end where it starts'):
        scenario_from_dict(_looped([[0.0, -0.03, 0.42], [1.0, 0.0, 0.42]]))
    with pytest.raises(ConfigError, match='loop: expected true/false'):
        scenario_from_dict({**_looped([[0.0, 0.0, 0.42]]), 'loop': 'yes'})


def test_interactive_scenario_is_the_paper_wall():
    s = load_scenario('interactive')
    assert s.scene.to_dict() == load_scenario('fig09_switch').scene.to_dict()


def test_a_nested_setting_without_a_range_is_refused_not_a_crash():
    from ethd_device.errors import ConfigError
    with pytest.raises(ConfigError, match='estimator.disc.radius_prior_std: cannot be set'):
        load_scenario('fig09_switch', ['estimator.disc.radius_prior_std=0'])
