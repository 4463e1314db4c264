"""
Scenarios: everything that defines one run, read from YAML, overridable with ``key=value``.

A scenario file holds ``name``, ``description``, ``duration`` (s), ``seed``, and the sections
``controller`` (fields of ControllerParams, e.g. mode, finger_radius), ``estimator``
(EstimatorConfig: method, accel_std, meas_std, min_sensors), ``finger`` (FingerParams: the
true radius and the operator's impedance), ``physics`` (PhysicsParams), ``sensors``
(``noise``: bool), ``trajectory`` (list of [t, x, y] waypoints, s and m, base frame) and
``scene`` (objects, see ethd_virtual_env.scene). Overrides use dotted keys:
``controller.mode=smooth``, ``finger.radius=0.009``, ``duration=3``; values are YAML.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, fields
import math
from pathlib import Path
from typing import Any

import yaml

from ethd_controller.controller import ControllerParams
from ethd_device.errors import ConfigError
from ethd_device.paths import package_data
from ethd_estimator.estimator import EstimatorConfig
from ethd_sim.physics import FingerParams, PhysicsParams
from ethd_sim.trajectory import Trajectory
from ethd_virtual_env.scene import Scene, scene_from_dict

PAPER_SCENARIOS = ('fig09_switch', 'fig10_switch_over', 'fig11_switch_under', 'fig12_smooth')

_SECTIONS = {
    'controller': ControllerParams,
    'estimator': EstimatorConfig,
    'finger': FingerParams,
    'physics': PhysicsParams,
}
_TOP = {'name', 'description', 'duration', 'seed', 'sensors', 'trajectory', 'scene',
        *_SECTIONS}


@dataclass(frozen=True)
class Scenario:
    """A parsed, validated scenario."""

    name: str
    description: str
    duration: float
    seed: int
    controller: ControllerParams
    estimator: EstimatorConfig
    finger: FingerParams
    physics: PhysicsParams
    sensor_noise: bool
    trajectory: Trajectory
    scene: Scene
    data: dict[str, Any]  # the plain data it was built from (stored with results)


def scenario_dir() -> Path:
    """Directory of the bundled scenario files (installed share, else the source tree)."""
    return package_data('ethd_sim', 'config', Path(__file__).resolve().parent.parent / 'config')


def find_scenario(name_or_path: str) -> Path:
    """Path of a scenario given by name (bundled) or by file path."""
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') and p.is_file():
        return p
    bundled = scenario_dir() / f'{name_or_path}.yaml'
    if bundled.is_file():
        return bundled
    names = sorted(q.stem for q in scenario_dir().glob('fig*.yaml'))
    raise ConfigError(f"scenario '{name_or_path}': no such file or bundled scenario "
                      f'(bundled: {", ".join(names)})')


def _coerce(section: str, key: str, value: Any, default: Any) -> Any:
    where = f'{section}.{key}'
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f'{where}: expected true/false, got {value!r}')
        return value
    if isinstance(default, (int, float)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f'{where}: expected a number, got {value!r}')
        if not math.isfinite(value):
            raise ConfigError(f'{where}: must be finite, got {value!r}')
        return type(default)(value) if isinstance(default, float) else value
    if isinstance(default, tuple):
        if not isinstance(value, (list, tuple)) or len(value) != len(default):
            raise ConfigError(f'{where}: expected a list of {len(default)} numbers')
        return tuple(_coerce(section, key, v, d) for v, d in zip(value, default))
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f'{where}: expected a string, got {value!r}')
        return value
    return value


def _section(name: str, cls: type, data: Any) -> Any:
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f'{name}: expected a mapping')
    defaults = cls()
    known = {f.name for f in fields(cls) if f.init}
    kwargs = {}
    for key, value in data.items():
        if key not in known:
            raise ConfigError(f"{name}.{key}: unknown key (known: {', '.join(sorted(known))})")
        kwargs[key] = _coerce(name, key, value, getattr(defaults, key))
    try:
        obj = cls(**kwargs)
    except (ValueError, TypeError) as exc:
        raise ConfigError(f'{name}: {exc}') from None
    if hasattr(obj, 'validated'):
        obj = obj.validated()
    return obj


def apply_override(data: dict[str, Any], assignment: str) -> None:
    """
    Apply one ``key=value`` (dotted key, YAML value) to scenario data in place.

    :raises ConfigError: unknown key or unparsable value, naming it.
    """
    if '=' not in assignment:
        raise ConfigError(f'--set {assignment!r}: expected key=value')
    key, raw = assignment.split('=', 1)
    key = key.strip()
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        raise ConfigError(f'--set {key}: cannot parse value {raw!r}') from None
    parts = key.split('.')
    if parts[0] not in _TOP:
        raise ConfigError(f"--set {key}: unknown key '{parts[0]}' "
                          f"(known: {', '.join(sorted(_TOP))})")
    if len(parts) == 2 and parts[0] in _SECTIONS:
        known = {f.name for f in fields(_SECTIONS[parts[0]]) if f.init}
        if parts[1] not in known:
            raise ConfigError(f"--set {key}: unknown key (known in {parts[0]}: "
                              f"{', '.join(sorted(known))})")
    node = data
    for p in parts[:-1]:
        nxt = node.get(p)
        if nxt is None:
            nxt = node[p] = {}
        if not isinstance(nxt, dict):
            raise ConfigError(f'--set {key}: {p} is not a section')
        node = nxt
    node[parts[-1]] = value


def scenario_from_dict(data: dict[str, Any]) -> Scenario:
    """Validate plain scenario data."""
    if not isinstance(data, dict):
        raise ConfigError('scenario: expected a mapping')
    unknown = set(data) - _TOP
    if unknown:
        raise ConfigError(f"scenario: unknown key(s) {', '.join(sorted(unknown))}")
    duration = data.get('duration', 4.5)
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) \
            or not 0 < duration <= 3600:
        raise ConfigError(f'duration: expected a number of seconds in (0, 3600], got {duration!r}')
    seed = data.get('seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ConfigError(f'seed: expected an integer, got {seed!r}')
    sensors = data.get('sensors') or {}
    if not isinstance(sensors, dict) or set(sensors) - {'noise'}:
        raise ConfigError('sensors: expected a mapping with key "noise"')
    noise = sensors.get('noise', True)
    if not isinstance(noise, bool):
        raise ConfigError('sensors.noise: expected true/false')
    traj = data.get('trajectory')
    if not isinstance(traj, list):
        raise ConfigError('trajectory: expected a list of [t, x, y] waypoints')
    return Scenario(
        name=str(data.get('name', 'scenario')),
        description=str(data.get('description', '')),
        duration=float(duration), seed=seed,
        controller=_section('controller', ControllerParams, data.get('controller')),
        estimator=_section('estimator', EstimatorConfig, data.get('estimator')),
        finger=_section('finger', FingerParams, data.get('finger')),
        physics=_section('physics', PhysicsParams, data.get('physics')),
        sensor_noise=noise,
        trajectory=Trajectory(traj),
        scene=scene_from_dict(data.get('scene')),
        data=copy.deepcopy(data),
    )


def load_scenario(name_or_path: str, overrides: list[str] | None = None) -> Scenario:
    """Read a scenario by name or path and apply ``key=value`` overrides."""
    path = find_scenario(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f'scenario file {path}: not valid YAML ({exc})') from None
    if not isinstance(data, dict):
        raise ConfigError(f'scenario file {path}: expected a mapping')
    data.setdefault('name', path.stem)
    for assignment in overrides or []:
        apply_override(data, assignment)
    return scenario_from_dict(data)
