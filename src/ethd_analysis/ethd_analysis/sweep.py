"""
Parameter sweeps: a grid of headless runs, the paper's claims per grid point, a table, a figure.

A sweep varies one scenario key over values, under one or more laws. Each law runs its paper
scenario (``switch``: fig09_switch, ``smooth``: fig12_smooth) with the key set to each value,
plus the sweep's fixed overrides (``set``, all laws; ``law_set``, per law). The key is a
dotted scenario key (``finger.radius``, ``controller.b_e``, ...) or the derived key
``approach_speed`` (m/s): the peak speed of the approach segment of the trajectory (the first
one that moves); that segment's duration becomes 1.875 |displacement| / speed (minimum jerk)
and the later waypoints and the duration shift with it.

Named sweeps are YAML files in ``ethd_sim``'s ``config/sweeps/`` (``name``, ``description``,
``key``, ``values``, ``laws``, optional ``set`` and ``law_set``). Pure module: no rclpy.
"""

from __future__ import annotations

from collections.abc import Callable
import copy
from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any

import yaml

from ethd_device.errors import ConfigError

#: the paper scenario each law runs in a sweep
LAW_SCENARIOS = {'switch': 'fig09_switch', 'smooth': 'fig12_smooth'}
#: the derived keys (not scenario fields): the peak speed of the trajectory's first moving
#: segment (the approach to the wall) or of its last one (the release)
DERIVED_KEYS = ('approach_speed', 'release_speed')
#: the claims of the paper tabulated per grid point: metric, label, format
SWEEP_METRICS = (
    ('touch_cycles_before_steady', 'contact cycles', '{:.0f}'),
    ('wall_gap_at_first_touch_mm', 'first-touch gap (mm)', '{:+.2f}'),
    ('parasitic_force_n', 'parasitic force (N)', '{:.2f}'),
    ('overshoot_contact_n', 'overshoot contact (N)', '{:.2f}'),
    ('overshoot_release_n', 'overshoot release (N)', '{:.2f}'),
    ('ft_peak_transition_n', 'F_t peak at transitions (N)', '{:.2f}'),
    ('fe_steady_ripple_n', 'F_e steady ripple (N)', '{:.3f}'),
    ('fe_peak_n', 'peak F_e (N)', '{:.2f}'),
    ('finger_force_peak_n', 'peak force on the finger (N)', '{:.2f}'),
)
#: minimum-jerk peak speed over mean speed
MIN_JERK_PEAK = 1.875
#: simulated seconds per wall second of one headless run on one process (``ethd bench``'s
#: ``sim_realtime_factor`` on a 2-core machine): the estimate printed before a sweep
HEADLESS_FACTOR = 5.7
#: a grid larger than this runs only when confirmed (``ethd sweep --yes``)
CONFIRM_ABOVE = 1000


@dataclass(frozen=True)
class SweepSpec:
    """One sweep: a key, its values, the laws, fixed overrides."""

    key: str
    values: tuple[Any, ...]
    laws: tuple[str, ...] = ('switch', 'smooth')
    sets: tuple[str, ...] = ()
    law_sets: dict[str, tuple[str, ...]] = field(default_factory=dict)
    name: str = 'sweep'
    description: str = ''

    def validated(self) -> SweepSpec:
        """
        Check the spec; return self.

        :raises ConfigError: naming the bad entry.
        """
        if not self.key or '=' in self.key:
            raise ConfigError(f'sweep key: expected a dotted key, got {self.key!r}')
        if not self.values:
            raise ConfigError(f'sweep {self.key}: no values')
        for law in self.laws:
            if law not in LAW_SCENARIOS:
                raise ConfigError(f"sweep law '{law}': expected one of "
                                  f"{', '.join(LAW_SCENARIOS)}")
        if not self.laws:
            raise ConfigError('sweep: no law')
        for law in self.law_sets:
            if law not in LAW_SCENARIOS:
                raise ConfigError(f"sweep law_set '{law}': not a law")
        return self


@dataclass(frozen=True)
class GridPoint:
    """One run of a sweep."""

    law: str
    value: Any
    scenario: str
    overrides: tuple[str, ...]   # scenario overrides, the swept key's last (or derived)
    derived: tuple[tuple[str, Any], ...] = ()


def parse_values(text: str) -> tuple[Any, ...]:
    """
    Comma-separated YAML values: ``'0.005,0.0075,0.01'`` -> (0.005, 0.0075, 0.01).

    :raises ConfigError: an empty or unparsable value.
    """
    out = []
    for part in text.split(','):
        part = part.strip()
        if not part:
            raise ConfigError(f'sweep values {text!r}: empty value')
        try:
            out.append(yaml.safe_load(part))
        except yaml.YAMLError:
            raise ConfigError(f'sweep values: cannot parse {part!r}') from None
    return tuple(out)


def parse_assignment(text: str) -> tuple[str, tuple[Any, ...]]:
    """``'KEY=V1,V2'`` -> (KEY, values); raises ConfigError without '='."""
    if '=' not in text:
        raise ConfigError(f'sweep {text!r}: expected KEY=V1,V2,...')
    key, raw = text.split('=', 1)
    return key.strip(), parse_values(raw)


def sweep_dir() -> Path:
    """Directory of the named sweeps (installed share, else the source tree)."""
    from ethd_sim.scenario import scenario_dir
    return scenario_dir() / 'sweeps'


def named_sweeps() -> list[str]:
    """Names of the bundled sweeps."""
    return sorted(p.stem for p in sweep_dir().glob('*.yaml'))


def load_sweep(name_or_path: str) -> SweepSpec:
    """
    A named sweep (``finger_radius``) or a sweep YAML file.

    :raises ConfigError: no such sweep, or a bad entry.
    """
    p = Path(name_or_path)
    if not (p.suffix in ('.yaml', '.yml') and p.is_file()):
        p = sweep_dir() / f'{name_or_path}.yaml'
    if not p.is_file():
        raise ConfigError(f"sweep '{name_or_path}': no such file or named sweep "
                          f"(named: {', '.join(named_sweeps())})")
    data = yaml.safe_load(p.read_text())
    if not isinstance(data, dict):
        raise ConfigError(f'sweep file {p}: expected a mapping')
    known = {'name', 'description', 'key', 'values', 'laws', 'set', 'law_set'}
    unknown = set(data) - known
    if unknown:
        raise ConfigError(f"sweep file {p}: unknown key(s) {', '.join(sorted(unknown))}")
    law_sets = {str(k): tuple(str(x) for x in (v or [])) for k, v in
                (data.get('law_set') or {}).items()}
    values = data.get('values') or []
    if not isinstance(values, list):
        raise ConfigError(f'sweep file {p}: values must be a list')
    return SweepSpec(key=str(data.get('key', '')), values=tuple(values),
                     laws=tuple(data.get('laws') or LAW_SCENARIOS),
                     sets=tuple(str(x) for x in (data.get('set') or [])), law_sets=law_sets,
                     name=str(data.get('name', p.stem)),
                     description=str(data.get('description', ''))).validated()


def expand_grid(spec: SweepSpec) -> list[GridPoint]:
    """
    The runs of a sweep: every law times every value, in that order.

    :param spec: the sweep.
    :return: one :class:`GridPoint` per run.
    """
    spec.validated()
    points = []
    for law in spec.laws:
        base = (f'controller.mode={law}', *spec.sets, *spec.law_sets.get(law, ()))
        for v in spec.values:
            if spec.key in DERIVED_KEYS:
                points.append(GridPoint(law, v, LAW_SCENARIOS[law], base, ((spec.key, v),)))
            else:
                points.append(GridPoint(law, v, LAW_SCENARIOS[law],
                                        (*base, f'{spec.key}={_yaml(v)}')))
    return points


def _yaml(v: Any) -> str:
    return yaml.safe_dump(v, default_flow_style=True).strip().removesuffix('...').strip()


def set_approach_speed(data: dict[str, Any], speed: float) -> None:
    """
    Rescale the approach segment (the first moving one) to the peak speed ``speed`` (m/s).

    Later waypoints and ``duration`` shift by the change of the segment's duration.

    :raises ConfigError: a speed <= 0 or a trajectory that never moves.
    """
    _set_segment_speed(data, speed, 'approach_speed', last=False)


def set_release_speed(data: dict[str, Any], speed: float) -> None:
    """
    Rescale the release segment (the last moving one) to the peak speed ``speed`` (m/s).

    Later waypoints and ``duration`` shift by the change of the segment's duration.

    :raises ConfigError: a speed <= 0 or a trajectory that never moves.
    """
    _set_segment_speed(data, speed, 'release_speed', last=True)


def _set_segment_speed(data: dict[str, Any], speed: float, key: str, last: bool) -> None:
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not speed > 0:
        raise ConfigError(f'{key}: expected a speed > 0 m/s, got {speed!r}')
    traj = [list(map(float, w)) for w in data.get('trajectory') or []]
    order = range(len(traj) - 2, -1, -1) if last else range(len(traj) - 1)
    for i in order:
        dist = math.hypot(traj[i + 1][1] - traj[i][1], traj[i + 1][2] - traj[i][2])
        if dist > 0:
            new = MIN_JERK_PEAK * dist / float(speed)
            shift = new - (traj[i + 1][0] - traj[i][0])
            for w in traj[i + 1:]:
                w[0] += shift
            data['trajectory'] = traj
            data['duration'] = float(data.get('duration', 4.5)) + shift
            return
    raise ConfigError(f'{key}: the trajectory never moves')


def point_scenario(point: GridPoint) -> Any:
    """The validated scenario of one grid point."""
    from ethd_sim.scenario import apply_override, find_scenario, scenario_from_dict
    path = find_scenario(point.scenario)
    data = yaml.safe_load(path.read_text())
    data.setdefault('name', path.stem)
    for assignment in point.overrides:
        apply_override(data, assignment)
    for key, v in point.derived:
        if key == 'approach_speed':
            set_approach_speed(data, v)
        elif key == 'release_speed':
            set_release_speed(data, v)
    data['name'] = f"{data['name']}-{point.law}-{point.value}"
    return scenario_from_dict(copy.deepcopy(data))


def run_point(point: GridPoint) -> dict[str, Any]:
    """
    Run one grid point headless; return its metrics (with ``law`` and ``value``).

    Top-level so that a process pool can pickle it.
    """
    from ethd_analysis.metrics import compute_metrics
    from ethd_sim.headless import run
    m = compute_metrics(run(point_scenario(point)).ticks)
    m['law'], m['value'] = point.law, point.value
    return m


def run_sweep(spec: SweepSpec, workers: int | None = None,
              progress: Callable[[int], None] | None = None, scheduler: str | None = None,
              results: Path | None = None, resume: bool = False) -> list[dict[str, Any]]:
    """
    Run every grid point: in a local process pool, or on a Dask cluster (``scheduler``).

    :param workers: local processes (None = os.cpu_count()); not used with ``scheduler``.
    :param progress: called with 1 after each finished point (and once per point resumed).
    :param scheduler: ``tcp://HOST:PORT`` of a running Dask scheduler
        (:mod:`ethd_analysis.dask_grid`); None: the local pool.
    :param results: a results file (:mod:`ethd_analysis.sweep_results`): each point's metrics
        are added to it as the point finishes.
    :param resume: keep the points already in ``results`` and run only the others (False:
        the file is started afresh).
    :return: the metrics per point, in grid order.
    :raises SweepInterrupted: a signal stopped it (the workers are gone, or the cluster's
        tasks cancelled); with the finished points' metrics, in grid order.
    """
    from ethd_analysis.pool import run_pool
    from ethd_analysis.sweep_results import ResultsFile
    points = expand_grid(spec)
    file = ResultsFile(results) if results is not None else None
    done: dict[int, dict[str, Any]] = {}
    if file is not None:
        if resume:
            done = file.load(points)
        else:
            file.clear()
    if progress is not None and done:
        progress(len(done))
    todo = [i for i in range(len(points)) if i not in done]

    def finished(j: int, m: dict[str, Any]) -> None:
        i = todo[j]
        done[i] = m
        if file is not None:
            file.add(points[i], m)

    try:
        if scheduler is None:
            run_pool(run_point, [points[i] for i in todo], workers, progress, finished)
        else:
            from ethd_analysis.dask_grid import run_on_cluster

            def tick(j: int, m: dict[str, Any]) -> None:
                finished(j, m)
                if progress is not None:
                    progress(1)
            run_on_cluster(run_point, [points[i] for i in todo], scheduler, tick)
    except KeyboardInterrupt:  # the pool's PoolInterrupted too: `done` has what it finished
        raise SweepInterrupted([done[i] for i in sorted(done)], len(points)) from None
    return [done[i] for i in range(len(points))]


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by a signal: ``results`` (grid order) of ``total`` points finished."""

    def __init__(self, results: list[dict[str, Any]], total: int) -> None:
        """:param results: the finished points' metrics. :param total: the grid's size."""
        super().__init__(f'{len(results)} of {total} runs finished')
        self.results = results
        self.total = total


def estimate(spec: SweepSpec, workers: int) -> tuple[int, float]:
    """
    The grid's size and its expected wall time (s) on ``workers`` processes.

    Simulated seconds per run from each law's first and last grid point (a derived speed
    changes the duration), at :data:`HEADLESS_FACTOR` times real time per process.
    """
    points = expand_grid(spec)
    sim_s = 0.0
    for law in spec.laws:
        own = [p for p in points if p.law == law]
        ends = own[:1] + own[1:][-1:]
        mean = sum(point_scenario(p).duration for p in ends) / len(ends)
        sim_s += mean * len(own)
    return len(points), sim_s / HEADLESS_FACTOR / max(1, min(workers, len(points)))


def estimate_text(n: int, seconds: float, workers: int) -> str:
    """``'600 runs on 2 workers: about 4 min'``."""
    if seconds < 90:
        t = f'{seconds:.0f} s'
    elif seconds < 5400:
        t = f'{seconds / 60:.0f} min'
    else:
        t = f'{seconds / 3600:.1f} h'
    return f"{n} run{'s' if n != 1 else ''} on {min(workers, n)} worker" \
        f"{'s' if min(workers, n) != 1 else ''}: about {t}"


def _fmt(fmt: str, v: Any) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return '-'
    return fmt.format(v)


def sweep_table(spec: SweepSpec, results: list[dict[str, Any]], note: str = '') -> str:
    """Markdown: one row per grid point, one column per claim (``note``: a line above)."""
    lines = [f'# Sweep {spec.name}: {spec.key}', '']
    if spec.description:
        lines += [spec.description, '']
    if note:
        lines += [note, '']
    fixed = [*spec.sets] + [f'{law}: {", ".join(v)}' for law, v in spec.law_sets.items() if v]
    if fixed:
        lines += ['Fixed: ' + '; '.join(fixed), '']
    lines.append(f'| law | {spec.key} | ' + ' | '.join(lbl for _, lbl, _ in SWEEP_METRICS)
                 + ' |')
    lines.append('|---|---|' + '---|' * len(SWEEP_METRICS))
    for r in results:
        lines.append(f"| {r['law']} | {r['value']} | "
                     + ' | '.join(_fmt(f, r.get(k)) for k, _, f in SWEEP_METRICS) + ' |')
    return '\n'.join(lines) + '\n'


def sweep_figure(spec: SweepSpec, results: list[dict[str, Any]], path: Path) -> Path:
    """One panel per claim: metric against the swept value, one line per law."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    n = len(SWEEP_METRICS)
    cols = 4
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3 * rows), squeeze=False)
    for ax, (key, label, _) in zip(axes.flat, SWEEP_METRICS):
        for law in spec.laws:
            pts = [(r['value'], r.get(key)) for r in results if r['law'] == law]
            xs = [float(x) for x, _ in pts]
            ys = [math.nan if y is None else float(y) for _, y in pts]
            ax.plot(xs, ys, marker='o', lw=1.2, label=law)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel(spec.key, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(f'sweep {spec.name}', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)


#: the files a sweep writes into its ``--out`` directory (the results file: a line per run)
SWEEP_FILES = ('sweep.md', 'sweep.png', 'sweep_results.jsonl')


def write_sweep(spec: SweepSpec, results: list[dict[str, Any]], out: Path,
                note: str = '') -> tuple[Path, Path]:
    """
    Write ``out/sweep.md`` and ``out/sweep.png``; return their paths.

    :param note: a line above the table (a partial sweep says so).
    :raises EthdError: ``out`` holds a sweep file the tools did not write
        (:func:`ethd_analysis.rundir.claim_out_dir`).
    """
    from ethd_analysis.rundir import claim_out_dir
    claim_out_dir(out, SWEEP_FILES)
    md = out / 'sweep.md'
    md.write_text(sweep_table(spec, results, note))
    return md, sweep_figure(spec, results, out / 'sweep.png')
