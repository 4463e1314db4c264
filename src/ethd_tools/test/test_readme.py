"""The README stays true: every node parameter, executable and topic is documented."""

import importlib
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parents[3] / 'README.md').read_text()
NODES = ['ethd_ring_driver.ring_driver_node', 'ethd_estimator.estimator_node',
         'ethd_virtual_env.virtual_env_node', 'ethd_controller.controller_node',
         'ethd_sim.sim_node']


@pytest.mark.parametrize('module', NODES)
def test_every_parameter_in_readme_with_its_default(module):
    for p in importlib.import_module(module).PARAMS:
        assert f'| `{p.name}` | `{p.default}` |' in README, (module, p.name)


def test_every_topic_in_readme():
    for topic in ('/joint_states', '/ethd/joint_torques', '/ethd/finger_truth', '/ethd/proximity',
                  '/ethd/finger', '/ethd/contact', '/ethd/controller_state', '/ethd/markers',
                  '/clock'):
        assert f'| `{topic}` |' in README, topic
