"""
What ``ethd teleop``'s keys do to the finger target (pure: no rclpy, no terminal).

Arrows move the goal by a step (right: +x, towards the paper's wall; up: +y); the push key
(space) moves it to ``push`` m beyond the nearest object's surface along its normal, and back
to where it was on the next press; ``m`` flips the control mode, ``q`` quits. The goal stays
in the device's workspace (``ethd_device.device.WORKSPACE_X`` / ``WORKSPACE_Y``, the bounds
the sim refuses targets outside of): a move or push beyond it stops at its edge.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from ethd_device.device import WORKSPACE_X, WORKSPACE_Y
from ethd_virtual_env.scene import Scene

#: Escape sequences of the arrow keys (normal and application cursor mode) -> key names.
ARROWS = {b'\x1b[A': 'up', b'\x1b[B': 'down', b'\x1b[C': 'right', b'\x1b[D': 'left',
          b'\x1bOA': 'up', b'\x1bOB': 'down', b'\x1bOC': 'right', b'\x1bOD': 'left'}
SINGLE = {b' ': 'push', b'm': 'mode', b'M': 'mode', b'q': 'quit', b'Q': 'quit',
          b'\x03': 'quit', b'\x04': 'quit'}
MOVES = {'up': (0.0, 1.0), 'down': (0.0, -1.0), 'right': (1.0, 0.0), 'left': (-1.0, 0.0)}
MODES = ('switch', 'smooth')


def parse_keys(data: bytes) -> list[str]:
    """Key names in a chunk read from the terminal (unknown bytes are dropped)."""
    keys = []
    i = 0
    while i < len(data):
        seq = data[i:i + 3]
        if seq in ARROWS:
            keys.append(ARROWS[seq])
            i += 3
            continue
        key = SINGLE.get(data[i:i + 1])
        if key:
            keys.append(key)
        i += 1
    return keys


def clamp_to_workspace(x: float, y: float) -> tuple[float, float]:
    """(x, y) moved onto the workspace's edge if it is outside (m, base frame)."""
    (x0, x1), (y0, y1) = WORKSPACE_X, WORKSPACE_Y
    return min(max(x, x0), x1), min(max(y, y0), y1)


def other_mode(mode: str) -> str:
    """The control mode ``m`` switches to."""
    return MODES[1] if mode == MODES[0] else MODES[0]


@dataclass
class Goal:
    """The teleop's finger goal (base frame, m) and its push state."""

    x: float
    y: float
    pushed_from: tuple[float, float] | None = None

    def move(self, key: str, step: float) -> bool:
        """
        An arrow: move by ``step`` m (ends a push), at most to the workspace's edge.

        :return: True when the edge stopped the move (the goal is on it).
        """
        dx, dy = MOVES[key]
        self.pushed_from = None
        want = (self.x + dx * step, self.y + dy * step)
        self.x, self.y = clamp_to_workspace(*want)
        return (self.x, self.y) != want

    def toggle_push(self, scene: Scene, push: float) -> bool:
        """
        Push ``push`` m beyond the nearest object's surface, or come back from a push.

        :return: False when there is no object to push into (nothing changes).
        """
        if self.pushed_from is not None:
            self.x, self.y = self.pushed_from
            self.pushed_from = None
            return True
        c = scene.contact(self.x, self.y, 0.0)
        if not (math.isfinite(c.cx) and math.isfinite(c.cy)):
            return False
        self.pushed_from = (self.x, self.y)
        # the closest surface point, then ``push`` on into the object (its normal points in)
        self.x, self.y = clamp_to_workspace(c.cx + c.nx * push, c.cy + c.ny * push)
        return True
