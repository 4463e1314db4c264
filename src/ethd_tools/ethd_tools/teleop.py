"""
``ethd teleop``: the operator's finger target from the keyboard, in a plain terminal.

Publishes ``ethd/operator_target`` (``geometry_msgs/PointStamped``, frame ``base``) for an
interactive sim (``ros2 run ethd_sim sim``, ``ethd up --interactive``). Keys (see
:mod:`ethd_tools.teleop_keys`): arrows move the target by ``--step``; space pushes it ``--push``
beyond the wall (the nearest object of ``--scene``, default the paper's wall) and releases it;
``m`` flips the controller's ``control_mode`` between switch and smooth through its parameter
service (read back to confirm); ``q`` (or Ctrl-C) quits. The screen shows the target, the sim's
finger target and finger (``ethd/finger_truth``), the mode and the controller's status
(``ethd/controller_state``). The terminal is put in non-canonical, no-echo mode and restored on
exit, on Ctrl-C and on SIGTERM/SIGHUP.
"""

from __future__ import annotations

import argparse
import os
import select
import signal
import sys
import termios
import threading
import time
from typing import Any

from ethd_bag.schema import STATUS_NAMES
from ethd_device.errors import EthdError

#: s, the spin thread's longest wait: :meth:`TeleopNode.close` joins it within this
SPIN_SLICE = 0.1


class TeleopError(EthdError):
    """ethd teleop cannot run (no terminal, bad scene)."""


class RawTerminal:
    """Non-canonical, no-echo input on ``fd`` for the ``with`` block; restored after."""

    def __init__(self, fd: int) -> None:
        """:param fd: a terminal's file descriptor."""
        if not os.isatty(fd):
            raise TeleopError('needs a terminal on standard input (run it in a shell)')
        self.fd = fd
        self.saved = termios.tcgetattr(fd)

    def __enter__(self) -> RawTerminal:
        """Switch the terminal to key-at-a-time input."""
        mode = termios.tcgetattr(self.fd)
        mode[3] &= ~(termios.ICANON | termios.ECHO)   # lflag; ISIG kept: Ctrl-C still works
        mode[6][termios.VMIN], mode[6][termios.VTIME] = 0, 0
        termios.tcsetattr(self.fd, termios.TCSAFLUSH, mode)
        sys.stdout.write('\x1b[?25l')  # hide the cursor
        return self

    def __exit__(self, *exc: object) -> None:
        """Restore the terminal as it was."""
        try:
            termios.tcsetattr(self.fd, termios.TCSAFLUSH, self.saved)
            sys.stdout.write('\x1b[?25h\n')
            sys.stdout.flush()
        except (termios.error, OSError):  # the terminal is gone (closed window): nothing to do
            pass

    def read(self, timeout: float) -> bytes:
        """Bytes typed within ``timeout`` s (b'' if none)."""
        ready, _, _ = select.select([self.fd], [], [], timeout)
        return os.read(self.fd, 64) if ready else b''


class TeleopNode:
    """The ROS side: target publisher, truth and controller-state subscriptions, params."""

    def __init__(self, controller: str, namespace: str) -> None:
        """Create the node (in ``namespace``) and spin it in a thread."""
        from geometry_msgs.msg import PointStamped
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions

        from ethd_msgs.msg import ControllerState, FingerTruth
        from ethd_ros.qos import stream_qos
        from ethd_ros.wire import subscribe
        from ethd_tools.param_client import ParamClient
        # the signals are this process's (Ctrl-C, SIGTERM, SIGHUP: see run), not rclpy's: its
        # handler would shut the context down under the spin thread
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        ns = namespace or None
        self.node = rclpy.create_node('ethd_teleop', namespace=ns)
        self._param_node = rclpy.create_node('ethd_teleop_params', namespace=ns)
        self._param_exec = SingleThreadedExecutor()
        self._param_exec.add_node(self._param_node)
        target = controller if controller.startswith('/') else \
            f"{namespace.rstrip('/')}/{controller}"
        self.params = ParamClient(self._param_node, target, timeout=3.0,
                                  executor=self._param_exec)
        self._point = PointStamped
        self.pub = self.node.create_publisher(
            PointStamped, 'ethd/operator_target',
            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.truth: Any = None
        self.state: Any = None
        subscribe(self.node, FingerTruth, 'ethd/finger_truth',
                  lambda m: setattr(self, 'truth', m), stream_qos(), local=False)
        subscribe(self.node, ControllerState, 'ethd/controller_state',
                  lambda m: setattr(self, 'state', m), stream_qos(), local=False)
        self._exec = SingleThreadedExecutor()
        self._exec.add_node(self.node)
        self._stop = threading.Event()
        self._spin = threading.Thread(target=self._spin_loop, name='ethd_teleop_spin')
        self._spin.start()

    def _spin_loop(self) -> None:
        """Spin until :meth:`close`; short waits, so that close can join this thread.

        A thread still inside rclpy's C++ when the interpreter exits is torn down by it:
        ``terminate called without an active exception``, SIGABRT.
        """
        try:
            while not self._stop.is_set() and self.node.context.ok():
                self._exec.spin_once(timeout_sec=SPIN_SLICE)
        except Exception:  # noqa: BLE001 - the context went down under a callback
            pass

    def send(self, x: float, y: float) -> None:
        """Publish the target (base frame)."""
        msg = self._point()
        msg.header.frame_id = 'base'
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.point.x, msg.point.y = float(x), float(y)
        self.pub.publish(msg)

    def close(self) -> None:
        """Stop and join the spin thread, then destroy the nodes and shut rclpy down."""
        import rclpy
        self._stop.set()
        self._spin.join(timeout=5.0)
        self._exec.shutdown(timeout_sec=1.0)
        self._param_exec.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        self._param_node.destroy_node()
        rclpy.try_shutdown()


def _screen(goal: Any, ros: TeleopNode, mode: str, note: str, step: float,
            push: float) -> str:
    lines = [f'ETHD teleop: arrows move the target {step * 1e3:g} mm | space: push '
             f'{push * 1e3:g} mm into the wall / release | m: switch <-> smooth | q: quit', '']
    if goal is None:
        lines.append('target: waiting for the sim (ethd/finger_truth) ...')
    else:
        lines.append(f'target: x {goal.x * 1e3:+8.2f} mm  y {goal.y * 1e3:+8.2f} mm'
                     + ('  [pushing]' if goal.pushed_from else ''))
    t = ros.truth
    if t is not None:
        lines.append(f'sim finger target: x {t.reference.x * 1e3:+8.2f} mm  '
                     f'y {t.reference.y * 1e3:+8.2f} mm   finger: x {t.position.x * 1e3:+8.2f} '
                     f'y {t.position.y * 1e3:+8.2f}   contact {abs(t.contact_force.x):.2f} N')
    s = ros.state
    if s is None:
        status = 'no controller_state yet'
    else:
        status = STATUS_NAMES.get(s.status, str(s.status)) + (' (zero torque)' if s.status else '')
    reason = f' ({s.status_reason})' if s is not None and s.status_reason else ''
    lines.append(f'control mode: {mode}   controller status: {status}{reason}')
    if s is not None:
        lines.append(f'F_e x {s.env_force.x:+6.2f} N   F_t x {s.tracking_force.x:+6.2f} N')
    lines += ['', note]
    return '\x1b[H\x1b[2J' + '\r\n'.join(lines) + '\r\n'


def run(step: float, push: float, controller: str, namespace: str,
        scene_file: str | None) -> int:
    """The teleop loop; the exit code."""
    from ethd_tools.teleop_keys import Goal, other_mode, parse_keys
    from ethd_virtual_env.scene import load_scene
    from ethd_virtual_env.virtual_env_node import default_scene_file
    for name, v in (('--step', step), ('--push', push)):
        if not 0.0 < v <= 0.05:  # NaN fails too
            raise TeleopError(f'{name}: expected a length in (0, 0.05] m, got {v}')
    scene = load_scene(scene_file or default_scene_file())
    term = RawTerminal(sys.stdin.fileno())
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _exit_on_signal)
    ros = TeleopNode(controller, namespace)
    goal: Goal | None = None
    mode, note = '?', ''
    last_sent = 0.0
    try:
        try:
            mode = str(ros.params.get(['control_mode'])['control_mode'])
        except EthdError as exc:
            note = f'controller: {exc}'
        with term:
            while True:
                if mode == '?' and ros.state is not None:
                    mode = str(ros.state.mode)  # the mode the controller runs
                if goal is None and ros.truth is not None:
                    goal = Goal(ros.truth.reference.x, ros.truth.reference.y)
                keys = parse_keys(term.read(0.1))
                changed = False
                for key in keys:
                    if key == 'quit':
                        return 0
                    if key == 'mode':
                        mode, note = _flip_mode(ros, mode, other_mode)
                    elif goal is None:
                        note = 'no sim yet: key ignored'
                    elif key == 'push':
                        changed = goal.toggle_push(scene, push)
                        note = 'push' if goal.pushed_from else 'release'
                    else:
                        changed, note = True, key
                        if goal.move(key, step):
                            note = f'{key}: stopped at the workspace edge ({_workspace()})'
                now = time.monotonic()
                if goal is not None and (changed or now - last_sent > 1.0):
                    ros.send(goal.x, goal.y)
                    last_sent = now
                sys.stdout.write(_screen(goal, ros, mode, note, step, push))
                sys.stdout.flush()
    except KeyboardInterrupt:
        return 0
    finally:
        ros.close()


def _workspace() -> str:
    """The workspace's bounds in words (mm)."""
    from ethd_device.device import WORKSPACE_X, WORKSPACE_Y
    (x0, x1), (y0, y1) = WORKSPACE_X, WORKSPACE_Y
    return f'x {x0 * 1e3:g}..{x1 * 1e3:g} mm, y {y0 * 1e3:g}..{y1 * 1e3:g} mm'


def _exit_on_signal(signum: int, _frame: Any) -> None:
    """SIGTERM/SIGHUP: leave through the finally blocks (the terminal is restored)."""
    raise SystemExit(128 + signum)


def _flip_mode(ros: TeleopNode, mode: str, other_mode: Any) -> tuple[str, str]:
    """Set the other control mode, read it back; (mode, note)."""
    try:
        if mode not in ('switch', 'smooth'):  # not known yet (controller not up at the start)
            mode = str(ros.params.get(['control_mode'])['control_mode'])
        want = other_mode(mode)
        ok, reason = ros.params.set('control_mode', want)
        now = str(ros.params.get(['control_mode'])['control_mode'])
    except EthdError as exc:
        return mode, f'mode not changed: {exc}'
    return now, (f'control_mode set to {now}' if ok else f'mode not changed: {reason}')


def main(argv: list[str] | None = None) -> int:
    """``ethd teleop`` (arguments as in :func:`add_arguments`)."""
    p = argparse.ArgumentParser(prog='ethd teleop')
    add_arguments(p)
    a = p.parse_args(argv)
    return run(a.step, a.push, a.controller, a.namespace, a.scene)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``ethd teleop``."""
    p.add_argument('--step', type=float, default=0.005, help='m an arrow moves the target')
    p.add_argument('--push', type=float, default=0.005,
                   help='m beyond the wall the push key moves the target')
    p.add_argument('--controller', default='ethd_controller',
                   help='the controller node whose control_mode m flips (relative: in the '
                        'namespace)')
    p.add_argument('--namespace', default='', metavar='NS', help="the graph's namespace")
    p.add_argument('--scene', default=None, metavar='FILE',
                   help="scene (or scenario) YAML the push key pushes into (default: the "
                        "paper's wall)")
