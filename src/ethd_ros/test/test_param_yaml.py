"""No parameter takes a value that ROS's command line reads as another type."""

import importlib

import pytest
import yaml

#: every node's parameter specs (the ring driver's with its backends')
MODULES = {
    'ethd_controller.controller_node': 'PARAMS', 'ethd_estimator.estimator_node': 'PARAMS',
    'ethd_virtual_env.virtual_env_node': 'PARAMS', 'ethd_sim.sim_node': 'PARAMS',
    'ethd_ring_driver.ring_driver_node': 'PARAMS',
}


def _specs():
    for module, name in MODULES.items():
        for spec in getattr(importlib.import_module(module), name):
            yield module, spec


@pytest.mark.parametrize('module, spec', list(_specs()), ids=lambda v: getattr(v, 'name', v))
def test_string_values_stay_strings_in_ros_yaml(module, spec):
    # `ros2 param set NODE NAME VALUE` and `-p NAME:=VALUE` parse VALUE as YAML: a string
    # parameter whose value reads as a bool (on, off, yes, no, true, false) or a number could
    # not be set from the command line, nor a `ros2 param dump` loaded back
    if not isinstance(spec.default, str):
        return
    for value in (spec.default, *spec.choices):
        if value:
            assert isinstance(yaml.safe_load(value), str), (module, spec.name, value)


def test_the_passivity_controller_is_a_bool():
    from ethd_controller.controller_node import PARAMS
    spec = next(s for s in PARAMS if s.name == 'passivity_control')
    assert spec.default is False and not spec.choices
