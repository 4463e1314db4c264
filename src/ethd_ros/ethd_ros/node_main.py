"""
The shared ``main`` of the ETHD nodes: executor, scheduling, clean start-up errors and stop.

- Executor (``ETHD_EXECUTOR``): ``events`` (default), rclpy's EventsExecutor, driven by a loop
  of ``spin_once`` (its ``spin()`` busy-loops at 100 % CPU and ignores SIGINT in rclpy 7.1.6);
  ``single``, the SingleThreadedExecutor (about twice the CPU per message, kept as the
  benchmark's baseline).
- Scheduling: ``ETHD_RT_PRIORITY`` > 0 asks for SCHED_FIFO at that priority for every thread
  of the process (the middleware's receive threads too: a loop thread at FIFO priority waiting
  for a message a normal-priority thread delivers would wait behind every other process), 0 for
  none; unset, the nodes' own :attr:`loop_priority` holds: in real time the sim and the
  controller ask for :data:`LOOP_PRIORITY` (as ros2_control's controller manager asks for its
  loop), the ring driver, the estimator and the virtual environment for
  :data:`SENSING_PRIORITY`, below it (measured beside two busy processes at normal priority,
  separate deployment: 87.4 % OK ticks with the sensing nodes at normal priority, 99.95 % at
  SCHED_FIFO 10).
  ``ETHD_CPUS`` (e.g. ``1`` or ``0,1``) asks for a CPU affinity. A refusal (no right to real-time
  scheduling) is logged, never fatal. The garbage
  collector's start-up objects are frozen (``gc.freeze``) so that collections during the loop
  stay short, and the interpreter switches threads every 0.2 ms instead of 5 ms.
- ``ETHD_PROFILE=/tmp/prof-{pid}.out``: a cProfile of the spin loop, written at the stop.
- Signals: the process owns SIGINT, SIGTERM and SIGHUP (rclpy is initialised without its own
  handlers). A handler only sets a flag; the spin loop sees it within ``SPIN_SLICE``, stops
  running callbacks, and only then are the nodes closed and destroyed and the context shut
  down. No callback is interrupted by KeyboardInterrupt (the EventsExecutor logs that as
  FATAL) and none publishes on a shut-down context. A second SIGINT during teardown (a
  terminal's Ctrl-C reaches the whole process group, and ``ros2 launch`` forwards one more)
  is ignored: no traceback.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import gc
import os
import signal
import sys

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from ethd_device.errors import EthdError

#: Environment variable choosing the executor: 'events' (default) or 'single'.
EXECUTOR_ENV = 'ETHD_EXECUTOR'
#: Environment variable: SCHED_FIFO priority (1-99) for the process; unset or 0: none.
PRIORITY_ENV = 'ETHD_RT_PRIORITY'
#: SCHED_FIFO priority the haptic loop's two processes (the drive, the controller) ask for in
#: real time unless ``ETHD_RT_PRIORITY`` says otherwise.
LOOP_PRIORITY = 20
#: SCHED_FIFO priority the sensing chain's nodes (the ring driver, the estimator, the virtual
#: environment) ask for in real time: below the loop's, above every normal process (a recorder,
#: a desktop's work), which would otherwise hold the finger state back for tens of ms.
SENSING_PRIORITY = 10
#: Environment variable: comma-separated CPUs the process may run on; unset: all.
CPUS_ENV = 'ETHD_CPUS'
#: s, the interpreter's thread switch interval (Python's default, 5 ms, is five periods).
SWITCH_INTERVAL = 0.0002
#: Environment variable: write a cProfile of the spin loop to this path (``{pid}`` expands).
PROFILE_ENV = 'ETHD_PROFILE'
#: s, the longest ``spin_once`` wait: a signal stops the loop within this
SPIN_SLICE = 0.1
#: the signals that stop a node, the recorder or the player cleanly
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def make_executor(context: rclpy.Context | None = None) -> Executor:
    """The executor named by ``ETHD_EXECUTOR``: 'events' (default) or 'single'."""
    kind = os.environ.get(EXECUTOR_ENV, 'events')
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    if kind != 'single':
        raise EthdError(f"{EXECUTOR_ENV}='{kind}': expected 'events' or 'single'")
    return SingleThreadedExecutor(context=context)


def spin(executor: Executor, context: rclpy.Context | None = None,
         stop: dict[str, int | None] | None = None) -> None:
    """
    Spin ``executor`` until the context shuts down or a signal is seen (``spin_once`` loop).

    :param stop: the flag of :func:`init_with_stop_flag`: the loop ends once
        ``stop['signal']`` is set (within :data:`SPIN_SLICE` s of the signal).
    """
    ok = (context or rclpy.get_default_context()).ok
    while ok() and (stop is None or stop['signal'] is None):
        executor.spin_once(timeout_sec=SPIN_SLICE)


def _all_threads_fifo(priority: int) -> None:
    """SCHED_FIFO at ``priority`` for every thread of this process (raises OSError if refused)."""
    tids = [int(t) for t in os.listdir('/proc/self/task')] if os.path.isdir('/proc/self/task') \
        else [0]
    for tid in tids:
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
        except ProcessLookupError:  # a thread that ended meanwhile
            pass


def tune_process(log: Callable[[str], None], default_priority: int = 0) -> None:
    """
    Apply ``ETHD_RT_PRIORITY`` / ``ETHD_CPUS`` (logging what was refused); freeze the GC.

    :param default_priority: the SCHED_FIFO priority when ``ETHD_RT_PRIORITY`` is unset or
        empty (0: normal scheduling).
    """
    prio = os.environ.get(PRIORITY_ENV, '').strip() or str(default_priority)
    cpus = os.environ.get(CPUS_ENV, '').strip()
    try:
        if int(prio) > 0:
            _all_threads_fifo(int(prio))
            log(f'scheduling: SCHED_FIFO priority {prio} (every thread; {PRIORITY_ENV}=0: '
                'normal)')
    except (ValueError, OSError) as exc:
        log(f'scheduling: SCHED_FIFO priority {prio} refused ({exc}); normal priority')
    try:
        if cpus:
            os.sched_setaffinity(0, {int(c) for c in cpus.split(',')})
            log(f'scheduling: CPUs {cpus}')
    except (ValueError, OSError) as exc:
        log(f'scheduling: {CPUS_ENV}={cpus} refused ({exc}); all CPUs')
    # a thread waking for its deadline (the sim's loop) waits at most this long for the GIL
    sys.setswitchinterval(SWITCH_INTERVAL)
    gc.collect()
    gc.freeze()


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
    run_nodes([factory], args)


def _startup_errors() -> tuple[type[BaseException], ...]:
    """Exceptions that mean a bad configuration (ours, or rclpy's parameter/argument checks)."""
    from rclpy import exceptions as ex
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
    return (EthdError, ex.ParameterException, ex.InvalidParameterTypeException,
            ex.InvalidParameterValueException, ex.ParameterUninitializedException,
            _rclpy.RCLError)


def run_nodes(factories: Sequence[Callable[[], Node]], args: list[str] | None = None,
              local_bus: bool = False) -> None:
    """
    Build the nodes (in order) and spin them on one executor until SIGINT/SIGTERM.

    Several factories compose nodes in one process, as ROS 2 composition does: each stays its
    own rclpy node with its name, parameters and topics.

    :param local_bus: messages between the nodes of this process are handed over directly
        (:func:`ethd_ros.wire.enable_local_bus`).
    """
    nodes: list[Node] = []
    code = 0
    sys.unraisablehook = _quiet_teardown_hook(sys.unraisablehook)
    try:
        try:
            stop = init_with_stop_flag(args, raise_until_armed=True)
        except RuntimeError as exc:  # rcl's argument parsing: a bad or missing params file
            raise EthdError(f'bad ROS arguments ({str(exc).splitlines()[0]}): check the '
                            '--params-file path and its YAML') from None
        if local_bus:
            from ethd_ros.wire import enable_local_bus
            enable_local_bus()
        for factory in factories:
            nodes.append(factory())
        executor = make_executor()
        for node in nodes:
            executor.add_node(node)
        tune_process(nodes[0].get_logger().info,
                     max(int(getattr(n, 'loop_priority', 0)) for n in nodes))
        stop['armed'] = 1  # from here on a signal only ends the spin loop
        profile = os.environ.get(PROFILE_ENV)
        if profile:
            import cProfile
            profiler = cProfile.Profile()
            profiler.enable()
            try:
                spin(executor, stop=stop)
            finally:
                profiler.disable()
                profiler.dump_stats(profile.replace('{pid}', str(os.getpid())))
        else:
            spin(executor, stop=stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _startup_errors() as exc:
        if isinstance(exc, RuntimeError) and ('Unable to convert call argument' in str(exc)
                                              or not rclpy.ok()):
            # A SIGINT that lands while rclpy's C++ layer converts a message surfaces as this
            # RuntimeError instead of KeyboardInterrupt; it is a stop, not a failure.
            pass
        else:
            print(f'error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}',
                  file=sys.stderr)
            code = 2
    except RuntimeError as exc:
        if 'Unable to convert call argument' not in str(exc) and rclpy.ok():
            raise
    finally:
        for sig in STOP_SIGNALS:  # a second Ctrl-C during teardown
            signal.signal(sig, signal.SIG_IGN)
        for node in reversed(nodes):
            close = getattr(node, 'close', None)
            if close is not None:
                close()
            node.destroy_node()
        try:
            rclpy.try_shutdown()
        except RuntimeError:  # rclpy's own signal handler shut the context down meanwhile
            pass
    if code:
        sys.exit(code)


def init_with_stop_flag(args: list[str] | None,
                        raise_until_armed: bool = False) -> dict[str, int | None]:
    """
    ``rclpy.init`` for processes that stop on a signal themselves (nodes, recorder, player).

    rclpy's own handlers are replaced by ones that only set ``flag['signal']``: the tool's loop
    checks it, then closes its files properly and leaves the ROS graph. The signals are
    :data:`STOP_SIGNALS`: SIGINT, SIGTERM, and SIGHUP (a closed terminal, a dropped ssh
    session: by default it killed the process on the spot, its node then stayed in the
    others' view of the graph for its DDS lease), unless SIGHUP is ignored (``nohup``).

    :param raise_until_armed: until ``flag['armed']`` is set (the spin loop starts), a signal
        raises KeyboardInterrupt instead, so that a start-up that waits (a device that does not
        answer) still ends on Ctrl-C; no callback runs before then.
    """
    from rclpy.signals import SignalHandlerOptions
    flag: dict[str, int | None] = {'signal': None, 'armed': None if raise_until_armed else 1}

    def on_signal(signum: int, _frame: object) -> None:
        flag['signal'] = signum
        if flag['armed'] is None:
            raise KeyboardInterrupt

    for sig in STOP_SIGNALS:
        if sig == signal.SIGHUP and signal.getsignal(sig) == signal.SIG_IGN:
            continue  # started under nohup: a hang-up is not a stop
        signal.signal(sig, on_signal)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    return flag
