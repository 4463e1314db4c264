"""
The ``ethd`` command line (pip-only install stand-in for ``ros2 run`` / ``ros2 bag``).

    ethd experiment --headless (--all | SCENARIO...) --out DIR [--set key=value ...]
    ethd analyze BAG... [--out DIR]
    ethd bag info BAG
    ethd run PKG EXE [args...]
    ethd smoke
    ethd bench
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys

from ethd_device.errors import EthdError


def _cmd_experiment(args: argparse.Namespace) -> int:
    from ethd_sim.scenario import PAPER_SCENARIOS
    from ethd_tools.experiment import comparison, metrics_table, run_headless
    if not args.headless:
        print('ethd experiment: graph runs are not available yet; use --headless',
              file=sys.stderr)
        return 2
    names = list(PAPER_SCENARIOS) if args.all else args.scenario
    if not names:
        print('ethd experiment: give --all or at least one SCENARIO', file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, recs = [], []
    for name in names:
        metrics, rec, sim_s = run_headless(name, out, args.set, args.storage)
        results.append(metrics)
        recs.append((metrics['scenario'], rec))
        print(f"{metrics['scenario']}: simulated {metrics['duration_s']:.2f} s in {sim_s:.2f} s "
              f'-> {out / metrics["scenario"]}')
    table = metrics_table(results)
    (out / 'metrics_table.md').write_text(table + '\n')
    comparison(recs, out / 'comparison.png')
    if args.all or len(names) > 1:
        print()
        print(table)
    return 0


def _cmd_analyze(args: argparse.Namespace) -> int:
    from ethd_tools.bag_read import read_recording
    from ethd_tools.experiment import analyse_recording, comparison, metrics_table
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, recs = [], []
    for bag in args.bag:
        rec = read_recording(bag)
        name = (rec.scenario or {}).get('name') or Path(bag).resolve().parent.name
        sub = out / name
        sub.mkdir(parents=True, exist_ok=True)
        results.append(analyse_recording(rec, sub, name))
        recs.append((name, rec))
    table = metrics_table(results)
    print(table)
    (out / 'metrics_table.md').write_text(table + '\n')
    comparison(recs, out / 'comparison.png')
    return 0


def _cmd_bag(args: argparse.Namespace) -> int:
    from ethd_tools.bag_read import bag_info
    duration, topics = bag_info(args.bag)
    print(f'bag: {args.bag}')
    print(f'duration: {duration:.3f} s   messages: {sum(c for _, c in topics.values())}')
    for topic, (typ, cnt) in sorted(topics.items()):
        rate = cnt / duration if duration > 0 else float('nan')
        print(f'  {topic:28s} {typ:34s} {cnt:8d} msgs  {rate:8.1f} Hz')
    return 0


def find_executable(pkg: str, exe: str) -> Path:
    """Find ``<prefix>/lib/<pkg>/<exe>`` on AMENT_PREFIX_PATH, the way ``ros2 run`` does."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if not prefix:
            continue
        path = Path(prefix) / 'lib' / pkg / exe
        if path.is_file() and os.access(path, os.X_OK):
            return path
    raise EthdError(f"no executable '{exe}' in package '{pkg}' on AMENT_PREFIX_PATH "
                    '(did you source scripts/env.sh or install/setup.bash?)')


def _cmd_run(args: argparse.Namespace) -> int:
    path = find_executable(args.pkg, args.exe)
    os.execv(str(path), [str(path), *args.args])
    return 0  # not reached


def _cmd_smoke(args: argparse.Namespace) -> int:
    from ethd_tools.smoke import smoke
    return smoke(timeout=args.timeout)


def _cmd_bench(args: argparse.Namespace) -> int:
    from ethd_tools.bench import bench
    print(json.dumps(bench(), indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser."""
    p = argparse.ArgumentParser(prog='ethd', description='ETHD control stack tools')
    sub = p.add_subparsers(dest='cmd', required=True)
    e = sub.add_parser('experiment', help="run scenarios (the paper's Figs 9-12)")
    e.add_argument('--headless', action='store_true', help='run the cores in one process')
    e.add_argument('--all', action='store_true', help='the four paper scenarios')
    e.add_argument('scenario', nargs='*', help='scenario names or YAML files')
    e.add_argument('--out', required=True, help='output directory')
    e.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='override a scenario value (dotted key), repeatable')
    e.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    e.set_defaults(func=_cmd_experiment)
    a = sub.add_parser('analyze', help='metrics and figures from bags')
    a.add_argument('bag', nargs='+')
    a.add_argument('--out', default='analysis')
    a.set_defaults(func=_cmd_analyze)
    b = sub.add_parser('bag', help='bag tools')
    b.add_argument('bag_cmd', choices=('info',))
    b.add_argument('bag')
    b.set_defaults(func=_cmd_bag)
    r = sub.add_parser('run', help='run a package executable (like ros2 run)')
    r.add_argument('pkg')
    r.add_argument('exe')
    r.add_argument('args', nargs=argparse.REMAINDER)
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser('smoke', help='start every node, check the graph, stop them')
    s.add_argument('--timeout', type=float, default=20.0)
    s.set_defaults(func=_cmd_smoke)
    be = sub.add_parser('bench', help='speed of the headless runner')
    be.set_defaults(func=_cmd_bench)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point; errors of the project print one line and exit 2."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except EthdError as exc:
        print(f'ethd {args.cmd}: error: {exc}', file=sys.stderr)
        return 2
    except (FileExistsError, FileNotFoundError) as exc:
        print(f'ethd {args.cmd}: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
