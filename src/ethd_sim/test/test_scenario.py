"""Scenario files and --set overrides."""

import pytest

from ethd_device.errors import ConfigError
from ethd_sim.scenario import PAPER_SCENARIOS, load_scenario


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


@pytest.mark.parametrize('override,match', [
    ('controller.bogus=1', 'controller.bogus'),
    ('nothing=1', 'nothing'),
    ('controller.mode=fast', 'control_mode'),
    ('finger.radius=abc', 'finger.radius'),
    ('controller.k_t=[1]', 'controller.k_t'),
    ('duration=-1', 'duration'),
    ('noequals', 'key=value'),
])
def test_bad_override_names_the_key(override, match):
    with pytest.raises(ConfigError, match=match):
        load_scenario('fig09_switch', [override])


def test_unknown_scenario_lists_bundled():
    with pytest.raises(ConfigError, match='fig12_smooth'):
        load_scenario('nope')
