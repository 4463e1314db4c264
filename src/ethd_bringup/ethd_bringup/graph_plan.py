"""
The processes of a graph run as data: what ``ethd up`` starts and the launch file declares.

One list of :class:`GraphProcess` (the recorder, the processing nodes, the sim last) is made by
:func:`graph_processes` from a run directory that :func:`ethd_bringup.graph_run.prepare` wrote;
:func:`ethd_bringup.graph_run.start_graph` starts each with :meth:`GraphProcess.command_args`,
``ethd_up.launch.py`` hands the same fields to ``launch_ros``'s ``Node`` (its own options as
``arguments``, the namespace as ``namespace``, the params file as ``parameters``: ``Node`` then
writes the one ``--ros-args`` itself).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ethd_bag.schema import CLOCK, MARKERS, TOPICS, normalise_namespace
from ethd_bringup.nodes import COMPOSED, DRIVE, EMULATOR, GRAPH, RECORDER, SIM, resolve_deployment
from ethd_ros.node_main import PRIORITY_ENV

#: SCHED_FIFO priority of the nodes in real time (``ethd up --realtime``).
REALTIME_PRIORITY = 20
#: s of messages per bag file of a graph run: a recorder killed with SIGKILL (no chance to close
#: its file) loses at most the last split, the finished ones form a readable bag
RECORD_SPLIT = 2.0
#: How much lower the recorder runs in real time (``nice``).
RECORDER_NICE = 5


def ros_args(namespace: str = '') -> list[str]:
    """``--ros-args`` and, in a namespace, ``-r __ns:=<namespace>``."""
    ns = normalise_namespace(namespace)
    return ['--ros-args', *(['-r', f'__ns:={ns}'] if ns else [])]


@dataclass(frozen=True)
class GraphProcess:
    """
    One process of a graph run.

    :ivar arguments: the executable's own options (before any ROS argument).
    :ivar namespace: the ROS namespace it runs in ('' the root, else e.g. '/left').
    :ivar params_file: its ROS params file, or None.
    :ivar priority: True: it asks for SCHED_FIFO (:data:`REALTIME_PRIORITY`, unless the
        environment names one); False: normal priority whatever the environment says; None:
        as the environment says.
    """

    pkg: str
    exe: str
    arguments: tuple[str, ...] = ()
    namespace: str = ''
    params_file: str | None = None
    priority: bool | None = None

    def ros_arguments(self) -> list[str]:
        """The ROS arguments without the leading ``--ros-args``: namespace, params file."""
        return [*(['-r', f'__ns:={self.namespace}'] if self.namespace else []),
                *(['--params-file', self.params_file] if self.params_file else [])]

    def command_args(self) -> list[str]:
        """Its command line after the executable: its options, then one ``--ros-args``."""
        ros = self.ros_arguments()
        return [*self.arguments, *(['--ros-args', *ros] if ros else [])]

    def env_additions(self, base: Mapping[str, str]) -> dict[str, str]:
        """
        What its environment needs on top of ``base`` for its priority.

        ``ETHD_RT_PRIORITY=0`` is normal priority (``ethd_ros.node_main.tune_process``).
        """
        if self.priority is True and PRIORITY_ENV not in base:
            return {PRIORITY_ENV: str(REALTIME_PRIORITY)}
        if self.priority is False and base.get(PRIORITY_ENV) != '0':
            return {PRIORITY_ENV: '0'}  # also over the node's own default (loop_priority)
        return {}


def recorder_options(d: Path, timing: str, storage: str = 'mcap',
                     split: float = RECORD_SPLIT) -> list[str]:
    """
    The recorder's own options for a graph run in ``d`` (the sim waits for its ready).

    :param split: s of messages per bag file (0: one file). Split, a recorder killed with
        SIGKILL leaves a readable bag of every finished file.
    """
    wait = [t.name for t in TOPICS] + [MARKERS[0]] + (
        [CLOCK[0]] if timing == 'lockstep' else [])
    # real time: the EventsExecutor (the SingleThreadedExecutor's exact receive stamps cost 60 %
    # of a core at 1 kHz x 7 topics, measured: the loop then misses periods on 2 cores)
    return ['-o', str(d / 'bag'), '--storage', storage, '--scenario', str(d / 'scenario.yaml'),
            '--stamps', 'header' if timing == 'lockstep' else 'receive',
            '--reliability', 'reliable' if timing == 'lockstep' else 'best_effort',
            '--executor', 'events', '--max-duration', str(split), '--wait-topics', *wait]


def recorder_args(d: Path, timing: str, storage: str = 'mcap', namespace: str = '',
                  split: float = RECORD_SPLIT) -> list[str]:
    """
    The recorder's command line for a graph run in ``d``.

    :func:`recorder_options`, then ``--ros-args -r __ns:=<namespace>`` in a namespace.

    :param namespace: the graph's namespace: the recorder runs in it, and records its topics
        (the topic names are relative: resolved in the recorder's namespace).
    """
    args = recorder_options(d, timing, storage, split)
    return args + (ros_args(namespace) if normalise_namespace(namespace) else [])


def graph_processes(d: Path, timing: str, storage: str = 'mcap', record: bool = True,
                    namespace: str = '', deployment: str = 'separate',
                    recorder_nice: int | None = None, local_bus: bool = True,
                    own: tuple[str, ...] = (), drive: str = 'topics') -> list[GraphProcess]:
    """
    The processes of a graph run in ``d``: the recorder (optional), the nodes, the sim last.

    The arguments are :func:`ethd_bringup.graph_run.start_graph`'s. In real time and
    composed, the two processes of the loop (the composed nodes and the sim) ask for SCHED_FIFO
    and a graph node in a process of its own (``own``) runs at normal priority: a third
    SCHED_FIFO process on two cores starves the others' DDS threads. Separate: no priority
    is set; the nodes ask for it themselves in real time (``loop_priority``: the sim and the
    controller SCHED_FIFO 20, the ring driver, the estimator and the virtual environment 10).

    :param drive: ``topics``: the sim last; ``canopen``: in its place the drive node
        (``ethd_drive drive``) and the emulated drives (``ethd_drive emulated_drives``), last.
        Composed in real time, both ask for SCHED_FIFO like the sim (the emulated drives stand
        in for hardware, which a loaded host cannot slow down).
    """
    deployment = resolve_deployment(deployment)
    ns = normalise_namespace(namespace)
    fifo = timing == 'realtime' and deployment == 'composed'
    if recorder_nice is None:
        recorder_nice = RECORDER_NICE if timing == 'realtime' else 0
    params = str(d / 'params.yaml')
    procs: list[GraphProcess] = []
    if record:
        nice = ('--nice', str(recorder_nice)) if recorder_nice else ()
        procs.append(GraphProcess(*RECORDER, (*nice, *recorder_options(d, timing, storage)), ns))
    if deployment == 'composed':
        inside = [exe for _, exe in GRAPH if exe not in own]
        procs.append(GraphProcess(*COMPOSED, ('--nodes', ','.join(inside),
                                              *(() if local_bus else ('--no-local-bus',))),
                                  ns, params, True if fifo else None))
        procs += [GraphProcess(pkg, exe, (), ns, params, False if fifo else None)
                  for pkg, exe in GRAPH if exe in own]
    else:
        procs += [GraphProcess(pkg, exe, (), ns, params) for pkg, exe in GRAPH]
    if drive == 'canopen':
        procs.append(GraphProcess(*DRIVE, (), ns, params, True if fifo else None))
        procs.append(GraphProcess(*EMULATOR, (), ns, params, True if fifo else None))
    else:
        procs.append(GraphProcess(*SIM, (), ns, params, True if fifo else None))
    return procs
