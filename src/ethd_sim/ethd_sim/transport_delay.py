"""
Transport delay between the controller and the drive: the scenario's ``delay`` section.

Pure (no rclpy): the headless runner and the sim node (lockstep and real time) use the same
two links, so that lockstep stays equal to headless with a delay set.

- **The torque path** (``delay.torque``, ``delay.jitter``, ``delay.drop``): every sim step one
  command enters the link (headless and lockstep: the controller's torque of that step; real
  time: the command the drive holds at that step, the newest arrived or zero past the drive's
  ``torque_timeout``). It is released ``round(torque / dt)`` steps later, plus a jitter drawn
  per command, uniform over the whole steps ``0 .. round(jitter / dt)`` (bounded: no command
  is later than ``torque + jitter``), or it is lost with probability ``drop``. Order is kept: a
  command never overtakes an earlier one (a later one released at the same step as an
  earlier one wins it; the earlier one is never applied), as on a fieldbus or one reliable
  writer. The draws come from a ``random.Random`` seeded with the scenario's seed, so a run is
  reproducible and its sensor noise is not changed by the delay.
- **A step without a release** (a lost command, or a jitter gap): the drive **holds** the last
  applied command for that period. This is what a CiA 402 drive in cyclic synchronous torque
  mode does: its target torque (0x6071) keeps its last value until the next process data
  arrives, and only its watchdog (here the sim's ``torque_timeout``, real time) zeroes it
  after a run of missed cycles. Zeroing on every lost frame would instead inject a torque
  pulse per loss, which is not what a drive does. Before the first command the drive holds
  zero torque.
- **The sensing path** (``delay.sensing``): ``joint_states`` (encoder positions, the drive's
  velocity estimate, the applied efforts) reach the controller and the estimator
  ``round(sensing / dt)`` steps late: the message published at step k holds step
  k - round(sensing / dt) (before that, step 0's). Its stamp stays that of step k (a drive that
  stamps its messages when it sends them; lockstep pairs stamps with steps), so the
  controller's timing guard does not see this delay. No jitter or loss here: a lost joint state
  would be a lost control tick, which lockstep cannot play. The sim's ground truth
  (``ethd/finger_truth``) is not delayed.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import random
from typing import Generic, TypeVar

T = TypeVar('T')


@dataclass(frozen=True)
class DelayParams:
    """The ``delay`` section of a scenario (s, and a probability); all zero: no delay."""

    torque: float = 0.0   # s, controller -> drive delay of each torque command (whole steps)
    jitter: float = 0.0   # s, extra delay per command: uniform in whole steps 0..jitter/dt
    drop: float = 0.0     # probability a command is lost: the drive holds the last applied
    sensing: float = 0.0  # s, drive -> controller delay of joint_states (whole steps)


def steps(seconds: float, dt: float) -> int:
    """Whole sim steps of ``seconds`` at period ``dt`` (rounded to the nearest)."""
    return int(round(seconds / dt))


class TransportDelay(Generic[T]):
    """
    A deterministic, seeded queue of (release step, item): one link of :class:`DelayParams`.

    Call :meth:`step` once per sim step, in step order: it sends the step's item and returns
    the item in force at that step. With no delay, jitter and loss (``identity``) it returns
    its input.
    """

    def __init__(self, delay_steps: int, initial: T, jitter_steps: int = 0, drop: float = 0.0,
                 seed: int | str = 0) -> None:
        """
        A link.

        :param delay_steps: steps from sending to release (>= 0).
        :param initial: the item in force before the first release (zero torque, step 0's state).
        :param jitter_steps: most extra steps per item (each drawn uniformly over 0 .. this).
        :param drop: probability an item is lost, in [0, 1].
        :param seed: seeds this link's draws (none are made without jitter and loss).
        :raises ValueError: a negative delay or jitter, a probability outside [0, 1].
        """
        if delay_steps < 0 or jitter_steps < 0:
            raise ValueError(f'delay and jitter must be >= 0 steps, got {delay_steps}, '
                             f'{jitter_steps}')
        if not 0.0 <= drop <= 1.0:
            raise ValueError(f'drop must be a probability in [0, 1], got {drop}')
        self.delay_steps, self.jitter_steps, self.drop = delay_steps, jitter_steps, drop
        self.identity = delay_steps == 0 and jitter_steps == 0 and drop == 0.0
        self._rng = random.Random(seed)
        self._queue: deque[tuple[int, T]] = deque()
        self._held = initial
        self._last_sent = -1      # the last step sent (a re-send of a step is ignored)
        self._last_release = -1   # order kept: no release before an earlier item's
        self.sent = 0             # items sent
        self.dropped = 0          # items lost
        self.held_steps = 0       # steps at which nothing was released (the held item applied)

    def send(self, step: int, item: T) -> None:
        """
        Send ``item`` at ``step``; a second send for a step already sent is ignored.

        The draws, when there are any: the loss first, then the jitter, two per item.
        """
        if step <= self._last_sent:
            return
        self._last_sent = step
        self.sent += 1
        release = step + self.delay_steps
        if self.drop > 0.0 or self.jitter_steps > 0:
            lost = self._rng.random() < self.drop
            release += self._rng.randint(0, self.jitter_steps)
            if lost:
                self.dropped += 1
                return
        release = max(release, self._last_release)
        self._last_release = release
        self._queue.append((release, item))

    def at(self, step: int) -> T:
        """The item in force at ``step``: the newest released at or before it, else the held."""
        fresh = False
        while self._queue and self._queue[0][0] <= step:
            self._held = self._queue.popleft()[1]
            fresh = True
        if not fresh:
            self.held_steps += 1
        return self._held

    def step(self, step: int, item: T) -> T:
        """
        :meth:`send` ``item`` at ``step``, then :meth:`at` ``step``.

        Without delay, jitter and loss (:attr:`identity`) it returns ``item`` at once (the 1 kHz
        loop's cost: nothing counted, nothing queued).
        """
        if self.identity:
            return item
        self.send(step, item)
        return self.at(step)

    def pending(self) -> int:
        """Items sent and not yet released."""
        return len(self._queue)


ZERO_TORQUE = (0.0, 0.0)


def torque_link(delay: DelayParams, dt: float, seed: int) -> TransportDelay[tuple[float, float]]:
    """The torque path of ``delay`` at period ``dt``, its draws seeded by the scenario's seed."""
    return TransportDelay(steps(delay.torque, dt), ZERO_TORQUE, steps(delay.jitter, dt),
                          delay.drop, f'ethd torque link {seed}')


def sensing_link(delay: DelayParams, dt: float, initial: T) -> TransportDelay[T]:
    """The sensing path of ``delay`` (a fixed delay), holding ``initial`` until its first."""
    return TransportDelay(steps(delay.sensing, dt), initial)
