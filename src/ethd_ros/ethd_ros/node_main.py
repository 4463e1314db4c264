"""The shared ``main`` of the ETHD nodes: clean start-up errors, clean stop on SIGINT/SIGTERM."""

from __future__ import annotations

from collections.abc import Callable
import os
import sys

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from ethd_device.errors import EthdError

#: Environment variable choosing the executor: 'single' (default) or 'events'.
EXECUTOR_ENV = 'ETHD_EXECUTOR'


def make_executor() -> Executor:
    """The executor named by ``ETHD_EXECUTOR``: 'single' (default) or 'events'."""
    kind = os.environ.get(EXECUTOR_ENV, 'single')
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    if kind != 'single':
        raise EthdError(f"{EXECUTOR_ENV}='{kind}': expected 'single' or 'events'")
    return SingleThreadedExecutor()


def _quiet_teardown_hook(default: object) -> object:
    """An unraisable-exception hook that drops one known rclpy teardown message.

    A SIGINT that lands while rclpy builds a Task leaves a half-made Task whose ``__del__``
    fails with AttributeError '_exception' at exit: noise, not an error of the node.
    """
    def hook(u: object) -> None:
        exc = getattr(u, 'exc_value', None)
        obj = getattr(u, 'object', None)
        if isinstance(exc, AttributeError) and '_exception' in str(exc) and \
                getattr(obj, '__qualname__', '') == 'Task.__del__':
            return
        default(u)
    return hook


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> None:
    """
    Build the node with ``factory`` and spin it until SIGINT/SIGTERM.

    A configuration error at start-up (bad parameter, unreadable file) is printed as one line
    and exits with code 2; a signal, also during start-up, exits with code 0 and no traceback.
    """
    node = None
    code = 0
    sys.unraisablehook = _quiet_teardown_hook(sys.unraisablehook)
    try:
        rclpy.init(args=args)
        node = factory()
        executor = make_executor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError as exc:
        # A SIGINT that lands while rclpy's C++ layer converts a message surfaces as this
        # RuntimeError instead of KeyboardInterrupt; it is a stop, not a failure.
        if 'Unable to convert call argument' not in str(exc) and rclpy.ok():
            raise
    except EthdError as exc:
        print(f'error: {exc}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    if code:
        sys.exit(code)


def init_with_stop_flag(args: list[str]) -> dict[str, int | None]:
    """
    ``rclpy.init`` for tools that must finish their work on SIGINT/SIGTERM (recorder, player).

    rclpy's own handlers are replaced by ones that only set ``flag['signal']``: the tool's loop
    checks it, then closes its files properly.
    """
    import signal

    from rclpy.signals import SignalHandlerOptions
    flag: dict[str, int | None] = {'signal': None}

    def on_signal(signum: int, _frame: object) -> None:
        flag['signal'] = signum

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    return flag
