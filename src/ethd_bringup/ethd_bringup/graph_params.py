"""
A scenario as ROS parameters of the five nodes (pure: no rclpy).

``ethd up`` and the launch file write these into one ROS 2 params file
(``<node>: {ros__parameters: {...}}``) so that every node runs exactly the scenario the headless
runner runs: the same controller gains and radii, estimator settings, scene, sensor noise seed.
"""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import Any

from ethd_sim.scenario import Scenario

NODES = ('ethd_sim', 'ethd_ring_driver', 'ethd_estimator', 'ethd_virtual_env',
         'ethd_controller')


#: s, lockstep_timeout of the nodes in ``ethd up`` lockstep runs.
LOCKSTEP_TIMEOUT = 5.0


def node_parameters(scn: Scenario, scenario_file: str | Path, timing: str) -> dict[str, dict]:
    """
    Parameters of each node for ``scn``.

    :param scenario_file: the scenario YAML the sim and the virtual environment read (write the
        resolved scenario, overrides applied, and pass its path).
    :param timing: 'realtime' or 'lockstep'.
    """
    if timing not in ('realtime', 'lockstep'):
        raise ValueError(f"timing must be 'realtime' or 'lockstep', got '{timing}'")
    c, e = scn.controller, scn.estimator
    rate = 1.0 / scn.physics.dt
    lock = {'timing': timing}
    # a tick of a lockstep run waits this long for an input before it counts it missing: long
    # enough that a loaded machine never changes the result, short enough to see a dead node
    wait = {'lockstep_timeout': LOCKSTEP_TIMEOUT} if timing == 'lockstep' else {}
    # every field of the core's parameters is a node parameter of the same name (the mode is
    # control_mode; dt comes from the rate): a new gain reaches the node without a line here
    ctl: dict[str, Any] = {
        ('control_mode' if f.name == 'mode' else f.name):
            (list(v) if isinstance(v := getattr(c, f.name), tuple) else v)
        for f in fields(c) if f.name != 'dt'}
    ctl.update({'rate': rate, 'sensor_latency': scn.sensor_latency, **lock, **wait})
    return {
        'ethd_sim': {'scenario': str(scenario_file), 'exit_when_done': True, **lock},
        'ethd_ring_driver': {'backend': 'sim', 'noise': scn.sensor_noise, 'seed': scn.seed,
                             'ring_radius': scn.physics.ring_radius, 'control_rate': rate,
                             'sensor_count': e.sensor_count,
                             'noise_scale': scn.sensor_noise_scale,
                             'latency': scn.sensor_latency, **lock},
        'ethd_estimator': {'method': e.method, 'circle_model': e.circle_model,
                           'min_sensors': e.min_sensors,
                           'accel_std': e.accel_std, 'meas_std': e.meas_std,
                           'ring_radius': e.ring_radius, 'sensor_count': e.sensor_count,
                           'frame': e.frame, 'sensor_latency': scn.sensor_latency,
                           'rate': rate, **lock, **wait},
        'ethd_virtual_env': {'scene_file': str(scenario_file),
                             'finger_radius': c.finger_radius,
                             'ring_radius': c.ring_radius, **lock},
        'ethd_controller': ctl,
    }


def params_file_data(params: dict[str, dict], namespace: str = '') -> dict[str, dict]:
    """
    The ROS 2 params-file layout of :func:`node_parameters`' result.

    :param namespace: the nodes' namespace (e.g. '/left'): the keys are then the nodes' fully
        qualified names (a bare node name only matches a node in the root namespace).
    """
    return {(f'{namespace}/{node}' if namespace else node): {'ros__parameters': values}
            for node, values in params.items()}
