"""
Calibration: the joint offsets of a device file, from its encoders at a known pose.

``ethd drive calibrate [--device-file FILE] [--pose Q1,Q2] [--write]``. The procedure
(docs: real device): put the device in the calibration pose (``calibration.pose`` of the
device file, or ``--pose``: e.g. both proximal links against their end stops, or in a jig),
hold it still, run the command. It connects to the drives and configures them as the drive
node does, but never enables them (no torque: the drives stay in SWITCH ON DISABLED), reads
each drive's position count (0x6064) by SDO :data:`READS` times, refuses a device that moved
(the counts spread over more than :data:`STILL_COUNTS`), and gives each joint the offset
``pose - direction * counts * rad_per_count``, so that the counts read map to the pose. With
``--write`` the offsets, the pose and the date go into the device file (the previous file is
kept as ``FILE.bak``; comments are not kept). Until a device file has offsets the drive node
applies no torque; outside the joint limits it applies none either.

An incremental encoder's count starts again at each power-up: calibrate after every power
cycle of the drives, or let the drives home on their index pulse at power-up (their own homing
mode, configured with the drive's tools) so that count 0 is the same place every time.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
import shutil
import time

import yaml

from ethd_device.errors import ConfigError
from ethd_drive.canopen_master import CanopenMaster
from ethd_drive.device_file import DeviceFile, load_device_file

#: SDO reads of each drive's position, and the most they may spread (counts)
READS = 20
STILL_COUNTS = 2


def check_pose(device: DeviceFile, pose: tuple[float, float]) -> None:
    """Refuse a calibration pose outside the joint limits. Pure."""
    for j, q in zip(device.joints, pose):
        lo, hi = j.joint_limits
        if not lo <= q <= hi:
            raise ConfigError(f'calibration pose: {j.name} at {q} rad is outside its joint '
                              f'limits [{lo:g}, {hi:g}]')


def offsets_at(device: DeviceFile, counts: list[int], pose: tuple[float, float]
               ) -> tuple[float, float]:
    """The offsets that map ``counts`` to ``pose`` (rad). Pure."""
    check_pose(device, pose)
    return tuple(q - j.direction * n * j.rad_per_count
                 for j, n, q in zip(device.joints, counts, pose))


def read_still(master: CanopenMaster) -> list[int]:
    """The drives' counts, read :data:`READS` times; refused if they moved."""
    reads = []
    for _ in range(READS):
        reads.append(master.positions())
        time.sleep(0.01)
    out = []
    for i, link in enumerate(master.links):
        values = [r[i] for r in reads]
        if max(values) - min(values) > STILL_COUNTS:
            raise ConfigError(f'{link.joint.name} moved during the calibration (counts '
                              f'{min(values)}..{max(values)}): hold the device still in the pose')
        out.append(round(sum(values) / len(values)))
    return out


def write_offsets(device: DeviceFile, offsets: tuple[float, float],
                  pose: tuple[float, float]) -> Path:
    """Write the offsets, pose and date into the device file (a ``.bak`` kept); its path."""
    if device.path is None:
        raise ConfigError('the device file has no path to write to')
    data = dict(device.raw)
    joints = {k: dict(v) for k, v in data['joints'].items()}
    for j, off in zip(device.joints, offsets):
        joints[j.name]['offset'] = float(off)
    data['joints'] = joints
    cal = dict(data.get('calibration') or {})
    cal['pose'] = [float(pose[0]), float(pose[1])]
    cal['date'] = datetime.now(UTC).isoformat(timespec='seconds')
    data['calibration'] = cal
    shutil.copyfile(device.path, str(device.path) + '.bak')
    device.path.write_text(yaml.safe_dump(data, sort_keys=False))
    return device.path


def calibrate(device_file: str | None, pose: tuple[float, float] | None, write: bool,
              port: int = 0, timeout: float = 10.0) -> tuple[tuple[float, float], list[int]]:
    """
    Run the procedure (module's text); the offsets and the counts read.

    :raises ConfigError: no pose, a pose outside the limits, the device moved.
    :raises DriveError: the drives do not answer.
    """
    device = load_device_file(device_file)
    pose = pose or device.calibration_pose
    if pose is None:
        raise ConfigError('no calibration pose: give --pose Q1,Q2 (rad) or calibration.pose '
                          'in the device file')
    check_pose(device, pose)
    master = CanopenMaster(device, port, print)
    try:
        master.connect(timeout)
        counts = read_still(master)
    finally:
        master.close()
    offsets = offsets_at(device, counts, pose)
    if write:
        write_offsets(device, offsets, pose)
    return offsets, counts
