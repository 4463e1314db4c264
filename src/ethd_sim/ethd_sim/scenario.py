"""
Scenarios: everything that defines one run, read from YAML, overridable with ``key=value``.

A scenario file holds ``name``, ``description``, ``duration`` (s), ``seed``, and the sections
``controller`` (fields of ControllerParams, e.g. mode, finger_radius), ``estimator``
(EstimatorConfig: method, accel_std, meas_std, min_sensors), ``finger`` (FingerParams: the
true radius and the operator's impedance), ``physics`` (PhysicsParams), ``sensors``
(``noise``: bool), ``delay`` (transport delays between the controller and the drive:
``torque``, ``jitter``, ``drop``, ``sensing``, see :mod:`ethd_sim.transport_delay`),
``trajectory`` (list of [t, x, y] waypoints, s and m, base frame) and
``scene`` (objects and the optional ``blend_radius``, see ethd_virtual_env.scene), or instead
of ``trajectory`` a ``path`` (2-D lines, arcs and holds timed by a speed and an acceleration
limit, see :mod:`ethd_sim.paths`), optionally ``profile`` (a hardware profile of
:mod:`ethd_sim.profiles`: its keys go under the file's, which go under the overrides; default
``default``), and ``loop`` (bool, default false: the sim node then restarts the operator's
target every ``duration`` s and runs until stopped; it must end where it starts, so that it
restarts without a jump). Overrides use dotted keys:
``controller.mode=smooth``, ``finger.radius=0.009``, ``duration=3``; values are YAML.

Every value is checked: its type, and for a number the range in :data:`RANGES` (a ConfigError
names the dotted key and the allowed range). ``name`` must be a plain name
(``[A-Za-z0-9_.-]+``, not ``.`` or ``..``: it names the run's directory); a null name counts as
missing. Scenario files over :data:`MAX_FILE_BYTES` are refused before parsing, and parsed data
larger than :data:`MAX_NODES` values (counting YAML aliases each time they are used) or deeper
than the parser can nest is refused too.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, fields, is_dataclass
import math
from pathlib import Path
import re
from typing import Any

from ethd_controller.controller import (
    FINGER_RADIUS_RANGE,
    RING_RADIUS_RANGE,
    TORQUE_MAX,
    ControllerParams,
)
from ethd_controller.force_bound import FORCE_LIMIT_RANGE
from ethd_device.errors import ConfigError
from ethd_device.paths import package_data
from ethd_device.ring_sensors import COUNT_MAX
from ethd_device.safe_yaml import check_size, safe_yaml
from ethd_estimator.estimator import EstimatorConfig
from ethd_sim.paths import PATH_RANGES, Path2D, path_from_dict
from ethd_sim.physics import FingerParams, PhysicsParams
from ethd_sim.profiles import PROFILES, merge_under, profile_data
from ethd_sim.trajectory import Trajectory
from ethd_sim.transport_delay import DelayParams
from ethd_virtual_env.scene import BLEND_RADIUS_RANGE, Scene, scene_from_dict

PAPER_SCENARIOS = ('fig09_switch', 'fig10_switch_over', 'fig11_switch_under', 'fig12_smooth')

_SECTIONS = {
    'controller': ControllerParams,
    'estimator': EstimatorConfig,
    'finger': FingerParams,
    'physics': PhysicsParams,
    'delay': DelayParams,
}
_TOP = {'name', 'description', 'duration', 'seed', 'sensors', 'trajectory', 'scene',
        'profile', 'loop', 'path', *_SECTIONS}
#: keys of the ``sensors`` section (the simulated ring's sensing)
SENSOR_KEYS = ('noise', 'noise_scale', 'latency')
#: a scenario's name: it names the run's directory, so no separators, no '.'/'..'
NAME_RE = re.compile(r'[A-Za-z0-9_.-]+')
#: bytes, largest scenario file read
MAX_FILE_BYTES = 1_000_000
#: most values (mappings, lists, scalars; aliases counted at each use) in scenario data
MAX_NODES = 100_000
#: characters, longest description
MAX_DESCRIPTION = 10_000
_PERIOD = (1e-5, 1.0)  # s, control period: 1 Hz .. 100 kHz (the nodes' ``rate`` range)
#: inclusive range of every numeric scenario key (each element of a list value)
RANGES: dict[str, tuple[float, float]] = {
    'duration': (1e-3, 3600.0),
    'seed': (0, 2 ** 32 - 1),
    'controller.k_t': (0.0, 1000.0),
    'controller.b_t': (0.0, 100.0),
    'controller.k_e': (0.0, 1e5),
    'controller.b_e': (0.0, 1e3),
    'controller.alpha': (1e-6, 1e6),
    'controller.ring_radius': RING_RADIUS_RANGE,
    'controller.finger_radius': FINGER_RADIUS_RANGE,
    'controller.finger_radius_max': FINGER_RADIUS_RANGE,
    'controller.beta_floor': (1e-6, 1.0),
    'controller.torque_limit': (1e-6, TORQUE_MAX),
    'controller.dt': _PERIOD,
    'controller.dx_filter_hz': (0.1, 1e4),
    'controller.ring_vel_filter_hz': (0.1, 1e4),
    'controller.derivative_filter_hz': (0.1, 1e4),
    'controller.velocity_deadband': (0.0, 0.01),
    'controller.stale_timeout': (1e-4, 10.0),
    'controller.measurement_timeout': (1e-4, 10.0),
    'controller.timing_margin': (0.05, 4.0),
    'controller.radius_min_sensors': (3, 64),
    'controller.radius_max_residual': (1e-6, 0.005),
    'controller.radius_filter_tau': (1e-4, 10.0),
    'controller.radius_confidence': (1e-3, 1.0),
    'controller.passivity_damping_max': (0.0, 1000.0),
    'controller.force_limit': FORCE_LIMIT_RANGE,
    'controller.gain_ramp': (0.0, 10.0),
    'controller.gain_schedule_max': (1.0, 10.0),
    'estimator.ring_radius': RING_RADIUS_RANGE,
    'estimator.dt': _PERIOD,
    'estimator.accel_std': (1e-6, 1e4),
    'estimator.meas_std': (1e-9, 0.1),
    'estimator.min_sensors': (3, 64),
    'estimator.sensor_count': (3, 64),
    'estimator.calibration.gain': (1e-6, 100.0),
    'estimator.calibration.offset': (0.0, 0.01),
    'estimator.calibration.background': (0.0, COUNT_MAX - 1),
    'estimator.calibration.noise_rel': (0.0, 1.0),
    'estimator.calibration.noise_abs': (0.0, 1000.0),
    'finger.radius': FINGER_RADIUS_RANGE,
    'finger.mass': (1e-3, 10.0),
    'finger.stiffness': (0.0, 1e5),
    'finger.damping': (0.0, 1e3),
    'finger.tip_mass': (0.0, 1.0),
    'finger.tip_stiffness': (1.0, 1e5),
    'finger.tip_damping': (0.0, 1e3),
    'physics.contact_stiffness': (1.0, 1e6),
    'physics.contact_damping': (0.0, 1e4),
    'physics.substeps': (1, 1000),
    'physics.velocity_filter_hz': (1.0, 1e5),
    'physics.ring_radius': RING_RADIUS_RANGE,
    'physics.dt': _PERIOD,
    'sensors.noise_scale': (0.0, 100.0),
    'sensors.latency': (0.0, 0.1),
    'delay.torque': (0.0, 0.5),
    'delay.jitter': (0.0, 0.5),
    'delay.drop': (0.0, 1.0),
    'delay.sensing': (0.0, 0.5),
    'scene.blend_radius': BLEND_RADIUS_RANGE,  # checked by ethd_virtual_env.scene
    **PATH_RANGES,                             # checked by ethd_sim.paths
}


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
    trajectory: Trajectory | Path2D  # the ``trajectory`` waypoints, or the 2-D ``path``
    scene: Scene
    data: dict[str, Any]  # the plain data it was built from (stored with results)
    profile: str = 'default'       # the hardware profile (ethd_sim.profiles)
    sensor_noise_scale: float = 1.0  # x the count noise of the sensor model
    sensor_latency: float = 0.0    # s from a scan's sampling to its delivery
    loop: bool = False    # the sim node replays the trajectory every ``duration`` s
    delay: DelayParams = DelayParams()  # transport delays controller <-> drive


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


def _in_range(where: str, value: float) -> None:
    if where not in RANGES:  # a number of a nested setting no scenario may change
        raise ConfigError(f'{where}: cannot be set from a scenario')
    lo, hi = RANGES[where]
    if not lo <= value <= hi:
        raise ConfigError(f'{where}: {value!r} is outside the allowed range [{lo:g}, {hi:g}]')


def _coerce(section: str, key: str, value: Any, default: Any) -> Any:
    where = f'{section}.{key}'
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f'{where}: expected true/false, got {value!r}')
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f'{where}: expected an integer, got {value!r}')
        _in_range(where, value)
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f'{where}: expected a number, got {value!r}')
        if not math.isfinite(value):
            raise ConfigError(f'{where}: must be finite, got {value!r}')
        _in_range(where, value)
        return float(value)
    if isinstance(default, tuple):
        if not isinstance(value, (list, tuple)) or len(value) != len(default):
            raise ConfigError(f'{where}: expected a list of {len(default)} numbers')
        return tuple(_coerce(section, key, v, d) for v, d in zip(value, default))
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f'{where}: expected a string, got {value!r}')
        return value
    if is_dataclass(default):
        return _section(where, type(default), value)
    raise ConfigError(f'{where}: cannot be set from a scenario')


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
        if hasattr(obj, 'validated'):
            obj = obj.validated()
    except (ConfigError, ValueError, TypeError) as exc:
        raise ConfigError(f'{name}: {exc}') from None
    return obj


def _safe_yaml(text: str, where: str) -> Any:
    """yaml.safe_load, refusing oversized text and data, deep nesting, and bad YAML."""
    return safe_yaml(text, where, MAX_FILE_BYTES, MAX_NODES)


def _name(value: Any) -> str:
    """The scenario's name: missing or null gives 'scenario'; else a plain name."""
    if value is None:
        return 'scenario'
    if not isinstance(value, str) or not NAME_RE.fullmatch(value) or value in ('.', '..'):
        raise ConfigError(f'name: expected a plain name ([A-Za-z0-9_.-]+, not "." or ".."), '
                          f'got {value!r}')
    return value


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
        value = _safe_yaml(raw, f'--set {key}')
    except ConfigError:
        raise ConfigError(f'--set {key}: cannot parse value {raw[:80]!r}') from None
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
    check_size(data, 'scenario', MAX_NODES)
    profile = data.get('profile')
    profile = 'default' if profile is None else profile
    if not isinstance(profile, str) or profile not in PROFILES:
        raise ConfigError(f"profile: must be one of {', '.join(PROFILES)}, got {profile!r}")
    data = merge_under(profile_data(profile), data)  # profile < scenario file < overrides
    name = _name(data.get('name'))
    description = data.get('description')
    if description is None:
        description = ''
    if not isinstance(description, str) or len(description) > MAX_DESCRIPTION:
        raise ConfigError(f'description: expected a string of at most {MAX_DESCRIPTION} '
                          'characters')
    duration = data.get('duration', 4.5)
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) \
            or not math.isfinite(duration):
        raise ConfigError(f'duration: expected a number of seconds, got {duration!r}')
    _in_range('duration', duration)
    seed = data.get('seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ConfigError(f'seed: expected an integer, got {seed!r}')
    _in_range('seed', seed)
    sensors = data.get('sensors') or {}
    if not isinstance(sensors, dict) or set(sensors) - set(SENSOR_KEYS):
        raise ConfigError(f'sensors: expected a mapping with keys {", ".join(SENSOR_KEYS)}')
    noise = sensors.get('noise', True)
    if not isinstance(noise, bool):
        raise ConfigError('sensors.noise: expected true/false')
    sensing = {}
    for key, default in (('noise_scale', 1.0), ('latency', 0.0)):
        v = sensors.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ConfigError(f'sensors.{key}: expected a number, got {v!r}')
        _in_range(f'sensors.{key}', v)
        sensing[key] = float(v)
    traj = data.get('trajectory')
    loop = data.get('loop', False)
    if not isinstance(loop, bool):
        raise ConfigError(f'loop: expected true/false, got {loop!r}')
    target: Trajectory | Path2D
    if data.get('path') is not None:
        if traj is not None:
            raise ConfigError('path: give either trajectory or path, not both')
        target = path_from_dict(data['path'])
    elif not isinstance(traj, list):
        raise ConfigError('trajectory: expected a list of [t, x, y] waypoints (or a path)')
    else:
        target = Trajectory(traj)
    if loop:
        first, last = target.at(-math.inf)[:2], target.at(math.inf)[:2]
        if max(abs(a - b) for a, b in zip(first, last)) > 1e-9:
            raise ConfigError(f"loop: true needs the operator's target to end where it starts "
                              f'(it starts at {list(first)} and ends at {list(last)} m), so '
                              'that it restarts without a jump')
    return Scenario(
        name=name,
        description=description,
        duration=float(duration), seed=seed,
        controller=_section('controller', ControllerParams, data.get('controller')),
        estimator=_section('estimator', EstimatorConfig, data.get('estimator')),
        finger=_section('finger', FingerParams, data.get('finger')),
        physics=_section('physics', PhysicsParams, data.get('physics')),
        sensor_noise=noise,
        trajectory=target,
        scene=scene_from_dict(data.get('scene')),
        data=copy.deepcopy(data),
        profile=profile,
        sensor_noise_scale=sensing['noise_scale'],
        sensor_latency=sensing['latency'],
        loop=loop,
        delay=_section('delay', DelayParams, data.get('delay')),
    )


def load_scenario(name_or_path: str, overrides: list[str] | None = None) -> Scenario:
    """Read a scenario by name or path and apply ``key=value`` overrides."""
    path = find_scenario(name_or_path)
    where = f'scenario file {path}'
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise ConfigError(f'{where}: larger than {MAX_FILE_BYTES} bytes')
        text = path.read_text(encoding='utf-8')
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f'{where}: cannot read ({exc})') from None
    data = _safe_yaml(text, where)
    if not isinstance(data, dict):
        raise ConfigError(f'{where}: expected a mapping')
    if data.get('name') is None:  # missing or null
        data['name'] = path.stem
    for assignment in overrides or []:
        apply_override(data, assignment)
    return scenario_from_dict(data)
