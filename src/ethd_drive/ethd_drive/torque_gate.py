"""
What torque the drives may apply now: the newest command, checked. Pure (no rclpy).

Every cycle the drive node asks :meth:`TorqueGate.decide` for the set-points: the newest
``ethd/joint_torques`` command if it is fresh (received within ``timeout``: else the drives
stop, never holding a stale torque), each joint's torque limited to its ``torque_limit`` and
zero for a joint outside its ``joint_limits`` (or with no valid angle); no torque at all on a
device that is not calibrated.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ethd_drive.device_file import JointDrive


class Decision(NamedTuple):
    """The set-points of one cycle."""

    torque: tuple[float, float]   # N.m at the joints, as sent (the effort reported)
    stop: bool                    # quick stop, then disabled: the command is stale or missing
    reason: str                   # why not the command as it came ('' when it is)


#: s the first command may take after the cycle starts (the controller's first ticks)
FIRST_COMMAND = 0.5


class TorqueGate:
    """The newest command and the checks it must pass (see the module's text)."""

    def __init__(self, joints: tuple[JointDrive, JointDrive], timeout: float,
                 calibrated: bool) -> None:
        """:param timeout: s, a command received longer ago than this is stale."""
        self.joints = joints
        self.timeout = timeout
        self.calibrated = calibrated
        self.command: tuple[float, float] | None = None
        self.received = -math.inf   # s, monotonic
        self.since = math.inf       # s, monotonic: when the gate began to count (the start)

    def start(self, now: float) -> None:
        """The cycle starts: a command is expected within ``timeout`` from now."""
        self.since = now

    def take(self, torque: tuple[float, float] | None, now: float) -> None:
        """A command came (None: an invalid one, which counts as zero torque but fresh)."""
        self.command = torque if torque is not None else (0.0, 0.0)
        self.received = now

    def decide(self, now: float, q: tuple[float, float]) -> Decision:
        """The set-points at ``now`` (monotonic s) with the joints at ``q`` (rad)."""
        zero = (0.0, 0.0)
        if not self.calibrated:
            return Decision(zero, True, 'not calibrated: run ethd drive calibrate')
        newest = max(self.received, self.since)
        if self.command is None:
            if now - self.since > max(self.timeout, FIRST_COMMAND):
                return Decision(zero, True, f'no torque command in {FIRST_COMMAND:g} s')
            return Decision(zero, False, 'no torque command yet')
        if now - newest > self.timeout:
            return Decision(zero, True, f'stale torque command: the newest is '
                            f'{(now - self.received) * 1e3:.1f} ms old (timeout '
                            f'{self.timeout * 1e3:.0f} ms)')
        cmd = self.command or zero
        out, why = [], []
        for j, tau, angle in zip(self.joints, cmd, q):
            lo, hi = j.joint_limits
            if not (math.isfinite(angle) and lo <= angle <= hi):
                out.append(0.0)
                why.append(f'{j.name} at {angle:.3f} rad is outside its limits [{lo:g}, {hi:g}]')
            elif abs(tau) > j.torque_limit:
                out.append(math.copysign(j.torque_limit, tau))
                why.append(f'{j.name} limited to {j.torque_limit:g} N.m')
            else:
                out.append(float(tau))
        return Decision((out[0], out[1]), False, '; '.join(why))
