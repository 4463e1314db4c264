"""
``ethd up``: one scenario through the real node graph, in separate processes.

Writes ``DIR/<scenario>/scenario.yaml`` (overrides applied) and ``params.yaml`` (every node's
parameters, ROS 2 params-file layout), starts the recorder, the ring driver, estimator, virtual
environment and controller (deployment ``separate``: a process each; ``composed``: one process,
``ethd_bringup composed``; ``auto``: composed below 6 cores), then the sim (which exits when the
scenario is played), stops the rest with SIGINT, and analyses the bag as the headless runner
does: the directory ends up as ``{bag/, metrics.json, figure.png, scenario.yaml, params.yaml,
logs/}``.
"""

from __future__ import annotations

import math
from pathlib import Path
import signal
import time
from typing import Any

import yaml

from ethd_analysis.rundir import fresh_run_dir
from ethd_bag.schema import TOPICS, normalise_namespace
from ethd_bringup.graph_claim import GraphClaim
from ethd_bringup.graph_params import node_parameters, params_file_data

# the plan's names that callers of this module import from it (re-exported)
from ethd_bringup.graph_plan import REALTIME_PRIORITY as REALTIME_PRIORITY
from ethd_bringup.graph_plan import RECORD_SPLIT, graph_processes
from ethd_bringup.graph_plan import RECORDER_NICE as RECORDER_NICE
from ethd_bringup.graph_plan import recorder_args as recorder_args
from ethd_bringup.graph_plan import ros_args as ros_args
from ethd_bringup.nodes import (
    DRIVE_NODE,
    EMULATOR_NODE,
    GRAPH,
    RECORDER,
    RECORDER_NODE,
    SIM,
    joint_state_subscribers,
    resolve_deployment,
)
from ethd_bringup.process import NodeProcess, graph_occupants, start, stop_all
from ethd_bringup.up_options import interactive_params
from ethd_device.errors import EthdError
from ethd_ros.node_main import PRIORITY_ENV
from ethd_sim.scenario import load_scenario


class GraphError(EthdError):
    """A graph run failed (a node died, timed out, or left no bag)."""


def prepare(name: str, out: Path, timing: str, overrides: list[str] | None = None,
            param_overrides: dict[str, dict[str, Any]] | None = None,
            record: bool = True, namespace: str = '', deployment: str = 'separate',
            own: tuple[str, ...] = (), drive: str = 'topics',
            device_file: str = '') -> tuple[Any, Path]:
    """
    Write ``DIR/<scenario>/{scenario.yaml, params.yaml}`` for a graph run.

    :param drive: 'topics' (the sim) or 'canopen' (the drive node and the emulated drives,
        :func:`drive_parameters`); ``device_file`` their device file ('' the bundled one).

    :param record: a recorder will run (the sim waits for its subscription too).
    :param namespace: the graph's namespace ('' or e.g. '/left').
    :param deployment: 'separate', 'composed' or 'auto' (see :func:`start_graph`).
    :param own: composed: executables that still run in their own process.
    :return: the scenario and its run directory.
    """
    scn = load_scenario(name, overrides or [])
    d = fresh_run_dir(out, scn.name)
    (d / 'logs').mkdir()
    scen_file = d / 'scenario.yaml'
    scen_file.write_text(yaml.safe_dump(scn.data, sort_keys=False))
    params = node_parameters(scn, scen_file.resolve(), timing)
    # joint_states subscribers before step 0: estimator, env, controller (+ recorder)
    params['ethd_sim']['wait_subscribers'] = joint_state_subscribers(
        resolve_deployment(deployment), record, own)
    # and every node's inputs matched (and the recorder's): no message of step 0 is lost
    params['ethd_sim']['wait_for_nodes'] = ','.join(
        [pkg for pkg, _ in GRAPH] + ([RECORDER_NODE] if record else []))
    if drive == 'canopen':
        params.update(drive_parameters(params['ethd_sim'], device_file))
    for node, extra in (param_overrides or {}).items():
        params.setdefault(node, {}).update(extra)
    (d / 'params.yaml').write_text(yaml.safe_dump(
        params_file_data(params, normalise_namespace(namespace)), sort_keys=False))
    return scn, d


def drive_parameters(sim: dict[str, Any], device_file: str = '') -> dict[str, dict[str, Any]]:
    """
    The drive node's and the emulated drives' parameters in place of the sim's ``sim``.

    The drive node waits for the graph as the sim would; both use the device file
    (``device_file``, '' the bundled emulated one, made absolute) and a bus port of this ROS
    domain's own (:func:`bus_port`), so that two domains' emulated buses never mix.
    """
    import os
    dev = str(Path(device_file).resolve()) if device_file else ''
    port = bus_port(int(os.environ.get('ROS_DOMAIN_ID', '0') or 0))
    return {DRIVE_NODE: {'backend': 'canopen', 'device_file': dev, 'bus_port': port,
                         'wait_subscribers': sim['wait_subscribers'],
                         'wait_for_nodes': sim['wait_for_nodes']},
            EMULATOR_NODE: {'device_file': dev, 'bus_port': port, 'scenario': sim['scenario'],
                            'exit_when_done': True}}


def bus_port(domain: int) -> int:
    """The emulated bus's UDP port of ROS domain ``domain`` (43113 + domain)."""
    return 43113 + max(0, min(domain, 232))


def prepare_up(name: str, out: Path, timing: str, overrides: list[str] | None = None,
               param_overrides: dict[str, dict[str, Any]] | None = None, namespace: str = '',
               deployment: str = 'auto', interactive: bool = False,
               record: bool = True, drive: str = 'topics',
               device_file: str = '') -> tuple[Any, Path]:
    """
    :func:`prepare` for ``ethd up`` and its launch file: interactive, the sim's parameters too.

    :param interactive: the sim takes the finger target from outside and runs until stopped
        (:func:`ethd_bringup.up_options.interactive_params`).
    :return: the scenario and its run directory.
    """
    if interactive:
        param_overrides = interactive_params(param_overrides)
    return prepare(name, out, timing, overrides, param_overrides, record, namespace,
                   deployment, drive=drive, device_file=device_file)


def normal_priority(env: dict[str, str]) -> dict[str, str]:
    """
    ``env`` with normal priority: the environment of a node in its own process.

    ``ETHD_RT_PRIORITY=0``: in the composed real-time graph a node of its own runs at normal
    priority (a third SCHED_FIFO process on two cores starves the others' DDS threads); ``0``
    also overrides the node's own default (the sensing nodes ask for SCHED_FIFO 10).
    """
    return {**env, PRIORITY_ENV: '0'}


def start_graph(d: Path, timing: str, storage: str = 'mcap', record: bool = True,
                env: dict[str, str] | None = None, namespace: str = '',
                deployment: str = 'separate', recorder_nice: int | None = None,
                local_bus: bool = True, own: tuple[str, ...] = (),
                drive: str = 'topics') -> list[NodeProcess]:
    """
    Start the recorder (optional), the four nodes and the sim, all at once.

    The processes are :func:`ethd_bringup.graph_plan.graph_processes`' (the launch file
    declares the same). The sim waits for its subscribers before step 0. Returns the
    processes, the sim last.

    :param env: the processes' environment (default: this process's).
    :param namespace: every process runs with ``--ros-args -r __ns:=<namespace>``.
    :param deployment: 'separate' (a process per node), 'composed' (the four processing
        nodes in one process with the in-process bus) or 'auto' (composed below 6 cores);
        must be the one given to :func:`prepare`.
    :param recorder_nice: lower the recorder's priority by this much (default: 5 in real
        time, so the loop comes first; 0 in lockstep).
    :param local_bus: composed: hand messages between the nodes over in-process.
    :param own: composed: executables of the graph that still run in their own process (e.g.
        one to stop and restart); must be the ones given to :func:`prepare`.

    In real time and composed, the two processes of the loop (sim and composed nodes) ask for
    SCHED_FIFO priority :data:`REALTIME_PRIORITY` (refused without the right: logged, normal
    priority) unless ``ETHD_RT_PRIORITY`` is set in ``env``.
    """
    import os
    base = os.environ if env is None else env
    logs = d / 'logs'
    procs: list[NodeProcess] = []
    try:
        for p in graph_processes(d, timing, storage, record, namespace, deployment,
                                 recorder_nice, local_bus, own, drive):
            extra = p.env_additions(base)
            procs.append(start(p.pkg, p.exe, p.command_args(), logs,
                               {**base, **extra} if extra else env))
    except BaseException:
        stop_all(procs)
        raise
    return procs


def up(name: str, out: Path, timing: str = 'lockstep', overrides: list[str] | None = None,
       storage: str = 'mcap', timeout: float | None = None,
       param_overrides: dict[str, dict[str, Any]] | None = None,
       env: dict[str, str] | None = None, namespace: str = '', deployment: str = 'auto',
       interactive: bool = False, drive: str = 'topics', device_file: str = '') -> Path:
    """
    Run scenario ``name`` through the graph, recorded; return ``DIR/<scenario>``.

    :param param_overrides: extra parameters per node name.
    :param interactive: the sim takes the finger target from ``ethd/operator_target`` and
        ``/clicked_point`` (``ethd teleop``, RViz) and runs until SIGINT (Ctrl-C), which ends
        the run normally: the nodes are stopped, the bag closed, ``DIR/<scenario>`` returned.
    :param namespace: the graph's namespace ('' or e.g. '/left'): nodes, topics, recorder.
    :param deployment: 'auto' (composed below 6 cores), 'separate' or 'composed'.
    :param drive: 'topics' (the sim) or 'canopen' (real time only: the drive node and the
        emulated drives on ``device_file``, :func:`ethd_bringup.up_options.up_drive`).
    :raises GraphError: a node failed to start or exited badly, or the run timed out.
    :raises GraphBusy: another graph runs or starts in the namespace (nothing started or
        written).
    :raises GraphMixed: another source published on the graph's topics while it ran.
    """
    # the claim first, then the look: of two runs started together the later one refuses
    from ethd_bringup.up_options import up_drive
    drive = up_drive(drive, timing, interactive)
    with GraphClaim(namespace) as claim:
        check_graph_free(namespace, claim)
        scn, d = prepare_up(name, out, timing, overrides, param_overrides, namespace,
                            deployment, interactive, drive=drive, device_file=device_file)
        budget = timeout if timeout is not None else math.inf if interactive else \
            60.0 + scn.duration * (40.0 if timing == 'lockstep' else 3.0)
        procs = start_graph(d, timing, storage, True, env, namespace, deployment, drive=drive)
        return _run(scn.name, d, procs, budget, interactive, claim)


#: s between two counts of the publishers on the graph's topics while it runs
MIX_CHECK_PERIOD = 0.5


def _run(name: str, d: Path, procs: list[NodeProcess], budget: float, interactive: bool,
         claim: GraphClaim) -> Path:
    """Wait for the sim's end (or Ctrl-C), watching the nodes and the topics; stop the rest."""
    sim = procs[-1]
    topics = [t.name for t in TOPICS]
    try:
        t0 = time.monotonic()
        next_check, mixed_before = t0 + MIX_CHECK_PERIOD, []
        while sim.proc.poll() is None:
            now = time.monotonic()
            if now - t0 > budget:
                raise GraphError(f'{name}: not done after {budget:.0f} s '
                                 f'(sim log: {sim.tail(2)})')
            _check_alive(procs[:-1])
            if now >= next_check:  # twice in a row: a count is never too high by chance
                next_check, mixed = now + MIX_CHECK_PERIOD, claim.mixed(topics)
                if mixed and mixed_before:
                    raise GraphMixed(_mixed_text(name, d, claim.namespace, mixed))
                mixed_before = mixed
            time.sleep(0.05)
        if sim.proc.returncode != 0:
            raise GraphError(f'sim exited with code {sim.proc.returncode}: {sim.tail()}')
        time.sleep(0.3)  # the last step's messages reach the recorder
    except KeyboardInterrupt:
        # Ctrl-C: the terminal sent SIGINT to every node too; let them finish and close the bag
        stop_all(procs)  # (a second Ctrl-C meanwhile is held off)
        if interactive:
            return d
        raise Interrupted(f'{name}: interrupted; what was recorded is in {d / "bag"}'
                          ) from None
    finally:
        codes = stop_all(procs)
    bad = {n: c for n, c in codes.items() if c != 0}
    if bad:
        raise GraphError('exited badly: ' + ', '.join(
            f'{n} ({_exit_text(c)}): {next(p for p in procs if p.name == n).tail(2)}'
            for n, c in bad.items()))
    return d


class GraphMixed(GraphError):
    """Another source published on the graph's topics while it ran: its data are mixed."""

    #: the exit code of ``ethd`` (a run that failed, not a bad command line)
    exit_code = 1


def _mixed_text(name: str, d: Path, ns: str, mixed: list[str]) -> str:
    import os
    return (f"{name}: another source publishes in namespace '{ns}' on ROS domain "
            f"{os.environ.get('ROS_DOMAIN_ID', '0')}: more than one publisher on "
            f"{', '.join(mixed)} (a second graph, a bag player?). The two would mix: stopped; "
            f"what was recorded is in {d / 'bag'}")


class GraphBusy(EthdError):
    """Another ETHD graph already runs in the namespace on this ROS domain."""


def check_graph_free(namespace: str = '', claim: GraphClaim | None = None) -> None:
    """
    Refuse to start a second graph where one runs: the two would mix their data.

    :param claim: this run's claim on the namespace: an older claim there (a run that claimed
        it first, still starting or running) refuses this one too.
    :raises GraphBusy: naming what runs, and what to do instead.
    """
    import os
    names = [pkg for pkg, _ in GRAPH] + [SIM[0], RECORDER_NODE, DRIVE_NODE, EMULATOR_NODE]
    found = graph_occupants(namespace, names, [t.name for t in TOPICS],
                            also=claim.older if claim is not None else None)
    if found:
        ns = '/' + namespace.strip('/')
        raise GraphBusy(
            f"another ETHD graph runs in namespace '{ns}' on ROS domain "
            f"{os.environ.get('ROS_DOMAIN_ID', '0')}: {', '.join(found)}. The two would mix "
            'their data; stop it, or run this one with --namespace NAME or another '
            'ROS_DOMAIN_ID. Nothing was started or written.')


class Interrupted(EthdError):
    """A graph run stopped by SIGINT (Ctrl-C); its nodes stopped cleanly."""


def _exit_text(code: int) -> str:
    """An exit status in words: 'code 2', 'killed by SIGKILL'."""
    if code < 0:
        try:
            return f'killed by {signal.Signals(-code).name}'
        except ValueError:
            return f'killed by signal {-code}'
    return f'code {code}'


def _check_alive(procs: list[NodeProcess]) -> None:
    for p in procs:
        if p.proc.poll() is not None:
            what = ''
            if p.name == RECORDER[1]:
                what = (' (the bag keeps every finished file, up to the last '
                        f'{RECORD_SPLIT:g} s split before it stopped)')
            raise GraphError(f'{p.name} exited early, {_exit_text(p.proc.returncode)}{what}: '
                             f'{p.tail()}')
