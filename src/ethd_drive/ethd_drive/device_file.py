"""
The device file: a five-bar's two motors behind CiA 402 drives, described in YAML. Pure.

Sections (every number checked against :data:`RANGES`; a ConfigError names the dotted key and
the range):

- ``bus``: ``interface`` (a python-can interface name: ``socketcan``, ``pcan``, ``kvaser``,
  ... or ``udp_loopback``, the emulated bus of :mod:`ethd_drive.loopback_bus`), ``channel``
  (``can0``, ``PCAN_USBBUS1``, or the multicast group of ``udp_loopback``), ``port``
  (``udp_loopback`` only), ``bitrate`` (bit/s);
- ``sync_period`` (s, the drives' cycle: SYNC), ``torque_timeout`` (s: a torque command older
  than this stops the drives), ``heartbeat`` (``producer``: the master's heartbeat period,
  which the drives consume; ``consumer``: how long a drive's own heartbeat may be missing),
  ``master_node_id``;
- ``joints``: ``joint1`` and ``joint2`` (:data:`ethd_device.joints.JOINT_NAMES`), each with
  ``node_id``, ``eds`` (``builtin``: :mod:`ethd_drive.object_dictionary`; or an EDS file's
  path, relative to the device file), ``counts_per_rev`` (encoder counts per motor turn,
  quadrature included), ``gear_ratio`` (motor turns per joint turn), ``direction`` (+1 or -1:
  the motor's positive sense against the joint's), ``torque_constant`` (N.m/A, motor),
  ``rated_current`` (A: the drive's torque unit, 0x6076, is their product), ``velocity_unit``
  (what 0x606C counts: ``counts_per_s``, ``rpm`` or ``milli_rpm`` of the motor),
  ``joint_limits`` ([lo, hi] rad), ``torque_limit`` (N.m at the joint) and the calibration's
  ``offset`` (rad: the joint angle at position count 0; null: not calibrated, torque refused);
- ``calibration``: ``pose`` ([q1, q2] rad: the known pose the device is put in to calibrate),
  ``date`` (written by ``ethd drive calibrate``);
- ``emulation`` (the emulated drives only, :mod:`ethd_drive.emulated_drive`):
  ``encoder_zero`` ([q1, q2] rad: the joint angles at count 0 of the emulated encoders; default
  the joints' offsets, i.e. a calibrated device).

A joint angle is ``q = offset + direction * 2 pi * counts / (counts_per_rev * gear_ratio)``; a
joint torque ``tau`` is the motor torque ``direction * tau / gear_ratio`` (transmission losses
not modelled), sent as 0x6071 in thousandths of the rated torque.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from pathlib import Path
from typing import Any

from ethd_device.errors import ConfigError
from ethd_device.joints import JOINT_NAMES
from ethd_device.paths import package_data
from ethd_device.safe_yaml import safe_yaml

#: Largest device file read, bytes, and the most values in it.
MAX_FILE_BYTES = 64 * 1024
MAX_VALUES = 2000
#: The interface of the emulated bus (:mod:`ethd_drive.loopback_bus`).
LOOPBACK = 'udp_loopback'
VELOCITY_UNITS = {'counts_per_s': None, 'rpm': 2.0 * math.pi / 60.0,
                  'milli_rpm': 2.0 * math.pi / 60000.0}
#: dotted key -> (lo, hi), inclusive.
RANGES: dict[str, tuple[float, float]] = {
    'bus.port': (1024, 65535),
    'bus.bitrate': (10_000, 1_000_000),
    'sync_period': (0.0005, 0.01),
    'torque_timeout': (0.002, 0.5),
    'heartbeat.producer': (0.005, 1.0),
    'heartbeat.consumer': (0.01, 5.0),
    'master_node_id': (1, 127),
    'node_id': (1, 127),
    'counts_per_rev': (4, 2 ** 24),
    'gear_ratio': (0.01, 1000.0),
    'torque_constant': (1e-4, 10.0),
    'rated_current': (0.01, 200.0),
    'torque_limit': (0.0, 100.0),
    'joint_limits': (-2.0 * math.pi, 2.0 * math.pi),
    'offset': (-4.0 * math.pi, 4.0 * math.pi),
    'pose': (-2.0 * math.pi, 2.0 * math.pi),
    'encoder_zero': (-4.0 * math.pi, 4.0 * math.pi),
}
#: 0x6071 / 0x6072 are INTEGER16 / UNSIGNED16 thousandths of the rated torque.
PER_MILLE_MAX = 32767


@dataclass(frozen=True)
class JointDrive:
    """One joint's motor, encoder and drive."""

    name: str
    node_id: int
    eds: str                    # 'builtin' or an absolute EDS path
    counts_per_rev: int
    gear_ratio: float
    direction: int
    torque_constant: float      # N.m/A
    rated_current: float        # A
    velocity_unit: str
    joint_limits: tuple[float, float]
    torque_limit: float         # N.m at the joint
    offset: float | None        # rad at count 0; None: not calibrated

    @property
    def rated_torque(self) -> float:
        """N.m at the motor: the drive's torque unit (0x6076, held there in mN.m)."""
        return self.torque_constant * self.rated_current

    @property
    def rad_per_count(self) -> float:
        """Joint angle of one count, rad (the sign is :attr:`direction`'s)."""
        return 2.0 * math.pi / (self.counts_per_rev * self.gear_ratio)

    def angle(self, counts: int) -> float:
        """The joint angle of a position count (0x6064), rad; NaN when not calibrated."""
        if self.offset is None:
            return math.nan
        return self.offset + self.direction * counts * self.rad_per_count

    def counts(self, angle: float, zero: float) -> int:
        """The count at joint angle ``angle`` of an encoder whose count 0 is at ``zero``."""
        return int(round(self.direction * (angle - zero) / self.rad_per_count))

    def velocity(self, raw: int) -> float:
        """The joint velocity of a velocity value (0x606C), rad/s."""
        unit = VELOCITY_UNITS[self.velocity_unit]
        motor = raw * (2.0 * math.pi / self.counts_per_rev if unit is None else unit)
        return self.direction * motor / self.gear_ratio

    def velocity_raw(self, dq: float) -> int:
        """The velocity value (0x606C) of a joint velocity, rad/s."""
        unit = VELOCITY_UNITS[self.velocity_unit]
        motor = self.direction * dq * self.gear_ratio
        return int(round(motor / (2.0 * math.pi / self.counts_per_rev if unit is None else unit)))

    def per_mille(self, tau: float) -> int:
        """The target torque (0x6071) of a joint torque (N.m), limits not applied."""
        raw = round(1000.0 * self.direction * tau / (self.gear_ratio * self.rated_torque))
        return int(max(-PER_MILLE_MAX, min(PER_MILLE_MAX, raw)))

    def torque(self, per_mille: int) -> float:
        """The joint torque (N.m) of a torque value in thousandths of the rated torque."""
        return self.direction * per_mille * self.rated_torque * self.gear_ratio / 1000.0

    def max_torque_per_mille(self) -> int:
        """0x6072 (max torque) for :attr:`torque_limit`, rounded down."""
        raw = math.floor(1000.0 * self.torque_limit / (self.gear_ratio * self.rated_torque))
        return int(min(PER_MILLE_MAX, raw))


@dataclass(frozen=True)
class DeviceFile:
    """A device file, validated."""

    path: Path | None
    interface: str
    channel: str
    port: int
    bitrate: int
    sync_period: float
    torque_timeout: float
    heartbeat_producer: float
    heartbeat_consumer: float
    master_node_id: int
    joints: tuple[JointDrive, JointDrive]
    calibration_pose: tuple[float, float] | None
    calibration_date: str | None
    encoder_zero: tuple[float, float] | None
    raw: dict[str, Any]

    @property
    def calibrated(self) -> bool:
        """Every joint has an offset."""
        return all(j.offset is not None for j in self.joints)

    def emulated_zero(self) -> tuple[float, float]:
        """The emulated encoders' zero: ``emulation.encoder_zero``, else the offsets (or 0)."""
        if self.encoder_zero is not None:
            return self.encoder_zero
        return tuple(j.offset if j.offset is not None else 0.0 for j in self.joints)

    def with_offsets(self, offsets: tuple[float, float]) -> DeviceFile:
        """The same device with these offsets."""
        return replace(self, joints=tuple(replace(j, offset=float(o))
                                          for j, o in zip(self.joints, offsets)))


def bundled_device_file(name: str = 'emulated') -> Path:
    """The path of a bundled device file (``config/<name>.yaml`` of ethd_drive)."""
    here = Path(__file__).resolve().parent.parent / 'config'
    return package_data('ethd_drive', 'config', here) / f'{name}.yaml'


def _number(value: Any, key: str, rng: str | None = None, integer: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (
            integer and not isinstance(value, int)):
        raise ConfigError(f"{key}: expected {'an integer' if integer else 'a number'}, got "
                          f'{value!r}')
    if not math.isfinite(value):
        raise ConfigError(f'{key}: must be finite, got {value}')
    lo, hi = RANGES[rng or key]
    if not lo <= value <= hi:
        raise ConfigError(f'{key}: {value} is outside [{lo:g}, {hi:g}]')
    return value


def _pair(value: Any, key: str, rng: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ConfigError(f'{key}: expected two numbers, got {value!r}')
    return (float(_number(value[0], f'{key}[0]', rng)),
            float(_number(value[1], f'{key}[1]', rng)))


def _known_keys(mapping: dict[str, Any], allowed: set[str], what: str) -> None:
    """Refuse the keys of ``mapping`` not in ``allowed``, naming ``what`` holds them."""
    unknown = sorted(set(mapping) - allowed)
    if unknown:
        raise ConfigError(f"{what}: unknown key(s) {', '.join(map(str, unknown))} "
                          f"(known: {', '.join(sorted(allowed))})")


def _section(data: dict[str, Any], key: str, allowed: set[str], where: str) -> dict[str, Any]:
    sec = data.get(key, {})
    if sec is None:
        sec = {}
    if not isinstance(sec, dict):
        raise ConfigError(f'{where}{key}: expected a mapping, got {sec!r}')
    _known_keys(sec, allowed, f'{where}{key}')
    return sec


_JOINT_KEYS = {'node_id', 'eds', 'counts_per_rev', 'gear_ratio', 'direction', 'torque_constant',
               'rated_current', 'velocity_unit', 'joint_limits', 'torque_limit', 'offset'}
_TOP_KEYS = {'bus', 'sync_period', 'torque_timeout', 'heartbeat', 'master_node_id', 'joints',
             'calibration', 'emulation', 'description'}


def _joint(name: str, sec: dict[str, Any], base: Path | None) -> JointDrive:
    k = f'joints.{name}.'
    missing = sorted(_JOINT_KEYS - {'eds', 'velocity_unit', 'offset', 'direction'} - set(sec))
    if missing:
        raise ConfigError(f"joints.{name}: missing {', '.join(missing)}")
    eds = sec.get('eds', 'builtin')
    if not isinstance(eds, str) or not eds:
        raise ConfigError(f"{k}eds: expected 'builtin' or an EDS file path, got {eds!r}")
    if eds != 'builtin':
        path = Path(eds) if Path(eds).is_absolute() or base is None else base / eds
        if not path.is_file():
            raise ConfigError(f'{k}eds: no EDS file {path}')
        eds = str(path)
    direction = sec.get('direction', 1)
    if direction not in (1, -1) or isinstance(direction, bool):
        raise ConfigError(f'{k}direction: expected 1 or -1, got {direction!r}')
    unit = sec.get('velocity_unit', 'counts_per_s')
    if unit not in VELOCITY_UNITS:
        raise ConfigError(f"{k}velocity_unit: expected one of {', '.join(VELOCITY_UNITS)}, got "
                          f'{unit!r}')
    lo, hi = _pair(sec['joint_limits'], f'{k}joint_limits', 'joint_limits')
    if not lo < hi:
        raise ConfigError(f'{k}joint_limits: expected lo < hi, got [{lo}, {hi}]')
    offset = sec.get('offset')
    j = JointDrive(
        name=name, node_id=int(_number(sec['node_id'], f'{k}node_id', 'node_id', True)),
        eds=eds,
        counts_per_rev=int(_number(sec['counts_per_rev'], f'{k}counts_per_rev',
                                   'counts_per_rev', True)),
        gear_ratio=float(_number(sec['gear_ratio'], f'{k}gear_ratio', 'gear_ratio')),
        direction=int(direction),
        torque_constant=float(_number(sec['torque_constant'], f'{k}torque_constant',
                                      'torque_constant')),
        rated_current=float(_number(sec['rated_current'], f'{k}rated_current',
                                    'rated_current')),
        velocity_unit=unit, joint_limits=(lo, hi),
        torque_limit=float(_number(sec['torque_limit'], f'{k}torque_limit', 'torque_limit')),
        offset=None if offset is None else float(_number(offset, f'{k}offset', 'offset')))
    if j.max_torque_per_mille() >= PER_MILLE_MAX:
        raise ConfigError(f'{k}torque_limit: {j.torque_limit} N.m is more than the drive can '
                          f'be told (32767 thousandths of the rated torque, '
                          f'{j.torque(PER_MILLE_MAX):.3g} N.m at the joint)')
    return j


def device_from_dict(data: Any, path: Path | None = None) -> DeviceFile:
    """
    Validate parsed device-file data.

    :param path: the file it came from (EDS paths are relative to its directory).
    :raises ConfigError: naming the key and why.
    """
    if not isinstance(data, dict):
        raise ConfigError(f'device file: expected a mapping, got {type(data).__name__}')
    _known_keys(data, _TOP_KEYS, 'device file')
    bus = _section(data, 'bus', {'interface', 'channel', 'port', 'bitrate'}, '')
    interface = bus.get('interface', LOOPBACK)
    channel = bus.get('channel', '239.74.163.2' if interface == LOOPBACK else None)
    if not isinstance(interface, str) or not interface:
        raise ConfigError(f'bus.interface: expected a python-can interface name, got '
                          f'{interface!r}')
    if not isinstance(channel, str) or not channel:
        raise ConfigError(f'bus.channel: expected a channel name (e.g. can0), got {channel!r}')
    hb = _section(data, 'heartbeat', {'producer', 'consumer'}, '')
    cal = _section(data, 'calibration', {'pose', 'date'}, '')
    emu = _section(data, 'emulation', {'encoder_zero'}, '')
    joints_sec = _section(data, 'joints', set(JOINT_NAMES), '')
    missing = [n for n in JOINT_NAMES if n not in joints_sec]
    if missing:
        raise ConfigError(f"joints: missing {', '.join(missing)}")
    base = path.parent if path is not None else None
    joints = tuple(_joint(n, _section(joints_sec, n, _JOINT_KEYS, 'joints.'), base)
                   for n in JOINT_NAMES)
    ids = [j.node_id for j in joints]
    master = int(_number(data.get('master_node_id', 127), 'master_node_id', integer=True))
    if len(set(ids + [master])) != 3:
        raise ConfigError(f'node ids: the joints ({ids[0]}, {ids[1]}) and the master '
                          f'({master}) must differ')
    dev = DeviceFile(
        path=path, interface=interface, channel=channel,
        port=int(_number(bus.get('port', 43113), 'bus.port', integer=True)),
        bitrate=int(_number(bus.get('bitrate', 1_000_000), 'bus.bitrate', integer=True)),
        sync_period=float(_number(data.get('sync_period', 0.001), 'sync_period')),
        torque_timeout=float(_number(data.get('torque_timeout', 0.02), 'torque_timeout')),
        heartbeat_producer=float(_number(hb.get('producer', 0.01), 'heartbeat.producer')),
        heartbeat_consumer=float(_number(hb.get('consumer', 0.05), 'heartbeat.consumer')),
        master_node_id=master, joints=joints,
        calibration_pose=_pair(cal['pose'], 'calibration.pose', 'pose')
        if cal.get('pose') is not None else None,
        calibration_date=str(cal['date']) if cal.get('date') is not None else None,
        encoder_zero=_pair(emu['encoder_zero'], 'emulation.encoder_zero', 'encoder_zero')
        if emu.get('encoder_zero') is not None else None,
        raw=data)
    if dev.heartbeat_consumer <= dev.heartbeat_producer:
        raise ConfigError(f'heartbeat.consumer ({dev.heartbeat_consumer} s) must be longer '
                          f'than heartbeat.producer ({dev.heartbeat_producer} s)')
    if dev.torque_timeout < 2.0 * dev.sync_period:
        raise ConfigError(f'torque_timeout ({dev.torque_timeout} s) must be at least two '
                          f'sync periods ({2.0 * dev.sync_period} s)')
    return dev


def load_device_file(path: str | Path | None = None) -> DeviceFile:
    """
    Read and validate a device file (default: the bundled ``emulated.yaml``).

    :raises ConfigError: unreadable, too large, not YAML, or a bad value (named).
    """
    p = Path(path) if path else bundled_device_file()
    try:
        text = p.read_text()
    except OSError as exc:
        raise ConfigError(f'device file {p}: {exc.strerror or exc}') from None
    data = safe_yaml(text, f'device file {p}', MAX_FILE_BYTES, MAX_VALUES)
    try:
        return device_from_dict(data, p.resolve())
    except ConfigError as exc:
        raise ConfigError(f'device file {p}: {exc}') from None
