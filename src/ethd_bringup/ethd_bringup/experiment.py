"""
Experiment running: a scenario headless or through the node graph, its bag analysed.

Both leave ``DIR/<scenario>/{bag/, metrics.json, figure.png}`` (the graph run also
``scenario.yaml``, ``params.yaml`` and ``logs/``).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
import time
from typing import Any

from ethd_analysis.report import analyse_recording
from ethd_analysis.rundir import fresh_run_dir
from ethd_bag.bag_read import Recording, read_recording
from ethd_bag.bag_write import write_bag
from ethd_bringup.graph_run import GraphError, up
from ethd_sim.contact2d import CONTACT2D_SCENARIOS
from ethd_sim.headless import run
from ethd_sim.scenario import PAPER_SCENARIOS, load_scenario

#: named groups of scenarios (``ethd experiment --group NAME``): the paper's four (``--all``)
#: and the contact-in-2-D eight (``make run-2d``)
GROUPS: dict[str, tuple[str, ...]] = {'paper': PAPER_SCENARIOS, '2d': CONTACT2D_SCENARIOS}


def run_headless(name: str, out: Path, overrides: list[str], storage: str = 'mcap',
                 namespace: str = '') -> tuple[dict[str, Any], Recording, float]:
    """
    Play one scenario headless, write its bag, analyse the bag.

    :param namespace: the bag's topics are those of a graph in this namespace.

    :return: metrics, the recording read back from the bag, wall time of the simulation (s).
    """
    scn = load_scenario(name, overrides)
    out_dir = fresh_run_dir(out, scn.name)
    t0 = time.perf_counter()
    log = run(scn)
    sim_s = time.perf_counter() - t0
    write_bag(log, out_dir / 'bag', storage, scenario=scn.data, namespace=namespace)
    rec = read_recording(out_dir / 'bag')
    metrics = analyse_recording(rec, out_dir, scn.name)
    return metrics, rec, sim_s


def run_graph(name: str, out: Path, overrides: list[str], storage: str = 'mcap',
              timing: str = 'lockstep', namespace: str = '', timeout: float | None = None,
              deployment: str = 'auto', drive: str = 'topics',
              device_file: str = '') -> tuple[dict[str, Any], Recording, float]:
    """
    Play one scenario through the node graph (``ethd up``), analyse its bag.

    :param namespace: the graph's namespace ('' or e.g. '/left').
    :param deployment: 'auto', 'separate' or 'composed' (:func:`ethd_bringup.graph_run.up`).
    :param timeout: s for the whole run (default: from the scenario's duration).
    :param drive: 'topics' (the sim) or 'canopen' (the drive node, emulated drives on
        ``device_file``).

    :return: metrics, the recording, wall time of the whole run (s).
    """
    t0 = time.perf_counter()
    d = up(name, out, timing, overrides, storage, timeout, namespace=namespace,
           deployment=deployment, drive=drive, device_file=device_file)
    wall = time.perf_counter() - t0
    rec = read_recording(d / 'bag')
    metrics = analyse_recording(rec, d, d.name)
    check_some_valid(metrics, rec, d)
    return metrics, rec, wall


class NoValidTicks(GraphError):
    """A graph run whose controller refused every tick: it shows nothing of the law."""

    #: the exit code of ``ethd`` (a run that failed, not a bad command line)
    exit_code = 1


def check_some_valid(metrics: dict[str, Any], rec: Recording, d: Path) -> None:
    """
    Refuse a run none of whose ticks was valid (OK): zero torque all along, nothing to show.

    :raises NoValidTicks: naming the ticks by status and the reason given most often.
    """
    by = metrics.get('ticks_by_status') or {}
    total = sum(by.values())
    if not total or by.get('OK', 0):
        return
    reasons = Counter(r for r in rec.labels.get('status_reason', []) if r)
    why = f': {reasons.most_common(1)[0][0]}' if reasons else ''
    counts = ', '.join(f'{n} {s}' for s, n in by.items() if n)
    raise NoValidTicks(f'{d.name}: no valid tick in {total} ({counts}){why}. The bag and its '
                       f'analysis are in {d}')
