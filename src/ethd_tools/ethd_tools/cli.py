"""
The ``ethd`` command line (pip-only install stand-in for ``ros2 run`` / ``ros2 bag``).

    ethd experiment [--headless|--lockstep|--realtime] (--all | --group 2d | SCENARIO...) --out DIR
                    [--profile default|paper] [--namespace NS]
    ethd report --paper-profile DIR --default-profile DIR --out FILE
    ethd up SCENARIO [--lockstep|--realtime] --out DIR [--set key=value ...] [--namespace NS]
    ethd up [SCENARIO] --interactive --out DIR [--lockstep]
    ethd up SCENARIO --realtime --drive canopen [--device-file FILE] --out DIR
    ethd drive calibrate [--device-file FILE] [--pose Q1,Q2] [--write]
    ethd param get|set|list|describe|dump NODE [NAME [VALUE]]
    ethd teleop [--step M] [--push M] [--controller NODE] [--namespace NS]
    ethd analyze BAG... [--out DIR] [--rerun key=value ...]
    ethd bag info BAG | ethd bag record -o BAG ... | ethd bag play BAG ...
    ethd run PKG EXE [args...]
    ethd smoke
    ethd bench
    ethd sweep (KEY=V1,V2,... | --named NAME) [--law switch,smooth] [--profile P] [--out DIR]
               [--scheduler tcp://HOST:PORT] [--resume]
               [--set k=v ...]
    ethd view [BAG] [--namespace NS] [--screenshot PATH] ...
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import signal
import sys
from typing import Any

from ethd_device.errors import EthdError


def _cmd_experiment(args: argparse.Namespace) -> int:
    from ethd_analysis.contact2d import contact2d_table
    from ethd_analysis.report import comparison, graph_vs_headless, metrics_table, summary
    from ethd_bringup.experiment import GROUPS, run_graph, run_headless
    from ethd_sim.contact2d import CONTACT2D_SCENARIOS
    from ethd_sim.scenario import PAPER_SCENARIOS
    names = list(PAPER_SCENARIOS) if args.all else (
        list(GROUPS[args.group]) + args.scenario if args.group else args.scenario)
    args.set = _profile_sets(args)
    if not names:
        print('ethd experiment: give --all, --group NAME or at least one SCENARIO',
              file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, recs, checks = [], [], []
    how = 'headless' if args.headless else ('realtime' if args.realtime else 'lockstep')
    for name in names:
        if args.headless:
            metrics, rec, wall = run_headless(name, out, args.set, args.storage, args.namespace)
        else:
            metrics, rec, wall = run_graph(name, out, args.set, args.storage, how,
                                           args.namespace, deployment=args.deployment)
            if args.compare_headless:
                checks.append(graph_vs_headless(rec, name, args.set))
        _report_skipped(rec)
        results.append(metrics)
        recs.append((metrics['scenario'], rec))
        print(f'{summary(metrics, how, wall)} -> {out / metrics["scenario"]}', flush=True)
    table = metrics_table(results)
    (out / 'metrics_table.md').write_text(table + '\n')
    comparison(recs, out / 'comparison.png')
    if args.all or len(names) > 1:
        print()
        print(table)
    two_d = [m for m in results if m['scenario'] in CONTACT2D_SCENARIOS]
    if two_d:
        text = contact2d_table(two_d)
        (out / 'contact2d_table.md').write_text(text + '\n')
        print()
        print(text)
    if checks:
        text = '\n'.join(checks)
        (out / 'graph_vs_headless.md').write_text(text + '\n')
        print()
        print(text)
    return 0


def _profile_sets(args: argparse.Namespace) -> list[str]:
    """``--profile NAME`` as the override ``profile=NAME``, before the ``--set`` ones."""
    from ethd_bringup.up_options import scenario_overrides
    return scenario_overrides(args.profile, args.set)


def _cmd_report(args: argparse.Namespace) -> int:
    from ethd_analysis.profile_table import read_metrics, side_by_side
    table = side_by_side(read_metrics(Path(args.paper_profile)),
                         read_metrics(Path(args.default_profile)))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(table + '\n')
    print(table)
    return 0


def _cmd_up(args: argparse.Namespace) -> int:
    from ethd_bringup.experiment import run_graph
    from ethd_bringup.up_options import up_scenario, up_timing
    args.set = _profile_sets(args)
    timing = up_timing('lockstep' if args.lockstep else 'realtime' if args.realtime else None,
                       args.interactive)
    if args.interactive:
        from ethd_bringup.graph_run import up
        from ethd_bringup.up_options import up_drive
        up_drive(args.drive, timing, True)
        print('interactive: the finger target follows ethd/operator_target and /clicked_point '
              '(run `ethd teleop` in another terminal); Ctrl-C stops', flush=True)
        d = up(up_scenario(args.scenario, True), Path(args.out), timing, args.set,
               args.storage, namespace=args.namespace, deployment=args.deployment,
               interactive=True)
        print(f'interactive session stopped: bag in {d / "bag"}')
        # Ctrl-C is how a session ends (0); SIGTERM stopped it from outside (143)
        return 0 if _stopped_by['signal'] == signal.SIGINT else 128 + _stopped_by['signal']
    if not args.scenario:
        print('ethd up: give a SCENARIO (or --interactive)', file=sys.stderr)
        return 2
    from ethd_bringup.up_options import up_drive
    drive = up_drive(args.drive, timing)
    metrics, rec, wall = run_graph(args.scenario, Path(args.out), args.set, args.storage,
                                   timing, args.namespace, deployment=args.deployment,
                                   drive=drive, device_file=args.device_file or '')
    _report_skipped(rec)
    from ethd_analysis.report import summary
    print(f"{summary(metrics, timing, wall)} -> {Path(args.out) / metrics['scenario']}")
    return 0


def _cmd_drive(args: argparse.Namespace) -> int:
    from ethd_drive.calibrate import calibrate

    from ethd_device.errors import ConfigError
    pose = None
    if args.pose:
        try:
            q1, q2 = (float(v) for v in args.pose.split(','))
        except ValueError:
            raise ConfigError(f'--pose {args.pose!r}: expected Q1,Q2 in rad') from None
        pose = (q1, q2)
    offsets, counts = calibrate(args.device_file, pose, args.write, args.port)
    print(f'counts {counts[0]}, {counts[1]} -> offsets {offsets[0]:.6f}, {offsets[1]:.6f} rad'
          + (' (written to the device file)' if args.write else ' (not written: add --write)'))
    return 0


def _cmd_teleop(args: argparse.Namespace) -> int:
    from ethd_tools.teleop import run
    return run(args.step, args.push, args.controller, args.namespace, args.scene)


def _cmd_param(args: argparse.Namespace) -> int:
    from ethd_tools.param_client import run
    return run(args.action, args.node, args.rest, args.timeout)


def _rerun(rec: object, name: str, sub: Path, overrides: list[str]) -> None:
    from ethd_analysis.figures import rerun_figure
    from ethd_analysis.rerun import compare, rerun
    again = rerun(rec, overrides)
    c = compare(rec, again)
    (sub / 'rerun.json').write_text(json.dumps({'overrides': overrides, **c}, indent=2) + '\n')
    rerun_figure(rec.columns, again, f"{name}: recorded vs re-run with {' '.join(overrides)}",
                 sub / 'rerun.png')
    print(f"{name}: re-run with {' '.join(overrides)}: torque differs by "
          f"{c['torque_nm_rms']:.3g} N.m RMS (max {c['torque_nm_max']:.3g}); peak |F_e| "
          f"{c['env_force_peak_recorded_n']:.2f} N recorded, {c['env_force_peak_rerun_n']:.2f} N "
          f're-run -> {sub / "rerun.png"}')


def _report_skipped(rec: Any) -> None:
    """One line per topic on stderr for the messages the reader left out."""
    for line in rec.skipped_summary():
        print(f'{rec.path}: {line}', file=sys.stderr)


def _analysis_name(rec: Any, bag: str) -> str:
    """The sub-directory of a bag's analysis: its scenario's name, if plain, else its dir's."""
    from ethd_analysis.rundir import is_plain_name
    stored = (rec.scenario or {}).get('name')
    if isinstance(stored, str) and is_plain_name(stored):
        return stored
    parent = Path(bag).resolve().parent.name
    name = parent if is_plain_name(parent) else 'bag'
    if stored is not None:
        print(f'{bag}: scenario name {stored!r} in the metadata is not a plain name: '
              f'analysis written to {name}/', file=sys.stderr)
    return name


def _cmd_analyze(args: argparse.Namespace) -> int:
    from ethd_analysis.report import analyse_recording, comparison, metrics_table
    from ethd_bag.bag_read import read_recording
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, recs = [], []
    for bag in args.bag:
        rec = read_recording(bag)
        _report_skipped(rec)
        name = _analysis_name(rec, bag)
        sub = out / name
        sub.mkdir(parents=True, exist_ok=True)
        results.append(analyse_recording(rec, sub, name))
        recs.append((name, rec))
        if args.rerun:
            _rerun(rec, name, sub, args.rerun)
    table = metrics_table(results)
    print(table)
    (out / 'metrics_table.md').write_text(table + '\n')
    comparison(recs, out / 'comparison.png')
    return 0


def _cmd_bag(args: argparse.Namespace) -> int:
    if args.bag_cmd == 'record':
        from ethd_tools.recorder import main as record
        return record(args.rest)
    if args.bag_cmd == 'play':
        from ethd_tools.player import main as play
        return play(args.rest)
    from ethd_bag.bag_read import bag_info
    if len(args.rest) != 1:
        print('ethd bag info BAG', file=sys.stderr)
        return 2
    bag = args.rest[0]
    duration, topics = bag_info(bag)
    print(f'bag: {bag}')
    print(f'duration: {duration:.3f} s   messages: {sum(c for _, c in topics.values())}')
    for topic, (typ, cnt) in sorted(topics.items()):
        rate = cnt / duration if duration > 0 else float('nan')
        print(f'  {topic:28s} {typ:36s} {cnt:8d} msgs  {rate:8.1f} Hz')
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from ethd_bringup.process import find_executable
    path = find_executable(args.pkg, args.exe)
    os.execv(str(path), [str(path), *args.args])
    return 0  # not reached


def _cmd_smoke(args: argparse.Namespace) -> int:
    from ethd_tools.smoke import smoke
    return smoke(timeout=args.timeout)


def _kept_on_interrupt(what: str, where: Path) -> BaseException:
    """What a command stopped by a signal raises: one line saying where what it made is."""
    from ethd_bringup.graph_run import Interrupted
    return Interrupted(f'interrupted; {what} are in {where}')


def _cmd_bench(args: argparse.Namespace) -> int:
    if args.realtime:
        import tempfile

        from ethd_tools.bench_realtime import bench_realtime
        out = Path(tempfile.mkdtemp(prefix='ethd_bench_rt_'))
        try:
            report = bench_realtime(args.duration, args.levers, out=out)
        except KeyboardInterrupt:
            raise _kept_on_interrupt('the runs so far (bags, logs)', out) from None
        if args.json:
            Path(args.json).write_text(json.dumps(report, indent=2, default=str) + '\n')
        print(report['table'])
        print()
        print('lockstep fig12_smooth (4.5 s):', json.dumps(report.get('lockstep')))
        print('candidate / baseline:', json.dumps(report['ratios_candidate_to_baseline']))
        return 0
    from ethd_tools.bench import bench
    print(json.dumps(bench(), indent=2))
    return 0


def _cmd_soak(args: argparse.Namespace) -> int:
    if args.deployment and not args.faults:
        from ethd_device.errors import ConfigError
        raise ConfigError('--deployment is an option of the fault soak: add --faults')
    import tempfile
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(
        prefix='ethd_soak_faults_' if args.faults else 'ethd_soak_'))
    try:
        if args.faults:
            from ethd_tools.soak_faults import DEFAULT_DEPLOYMENT, soak_faults
            res = soak_faults(args.minutes, out,
                              deployment=args.deployment or DEFAULT_DEPLOYMENT)
            tail = [f"whole run: {json.dumps(res['whole_run'])}", f"figure: {res['figure']}"]
        else:
            from ethd_tools.bench_realtime import soak
            res = soak(args.minutes, out)
            tail = ['resident memory growth, first to last minute (MB): '
                    + json.dumps(res['rss_growth_mb'])]
    except KeyboardInterrupt:
        raise _kept_on_interrupt('the bag so far and the logs', out) from None
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2, default=str) + '\n')
    print(res['table'])
    print()
    print('\n'.join(tail))
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from tqdm import tqdm

    from ethd_analysis.pool import check_workers
    from ethd_analysis.rundir import claim_out_dir
    from ethd_analysis.sweep import (
        CONFIRM_ABOVE,
        SWEEP_FILES,
        SweepInterrupted,
        SweepSpec,
        estimate,
        estimate_text,
        load_sweep,
        parse_assignment,
        run_sweep,
        write_sweep,
    )
    from ethd_device.errors import ConfigError
    check_workers(args.workers)
    if (args.grid is None) == (args.named is None):
        raise ConfigError('give either KEY=V1,V2,... or --named NAME')
    # the profile is a scenario key like any other: --set profile=NAME, under the other --set
    sets = ((f'profile={args.profile}',) if args.profile else ()) + tuple(args.set)
    if args.named in ('zwidth', 'radius_estimate'):
        from ethd_analysis.named_studies import run_named
        return run_named(args.named, Path(args.out), args.law, sets, args.workers,
                         args.scheduler)
    if args.named is not None:
        spec = load_sweep(args.named)
    else:
        key, values = parse_assignment(args.grid)
        spec = SweepSpec(key=key, values=values, name=key)
    if args.law:
        spec = replace(spec, laws=tuple(x.strip() for x in args.law.split(',') if x.strip()))
    spec = replace(spec, sets=(*spec.sets, *sets)).validated()
    if args.scheduler is not None:
        if args.workers is not None:
            raise ConfigError('--workers is for the local pool: with --scheduler the '
                              "cluster's workers run the grid")
        from ethd_analysis.dask_grid import cluster_threads
        workers = cluster_threads(args.scheduler)
    else:
        workers = check_workers(args.workers)
    n, seconds = estimate(spec, workers)
    where = f' (the cluster at {args.scheduler})' if args.scheduler else ''
    print(f'sweep {spec.name}: {estimate_text(n, seconds, workers)}{where}', flush=True)
    if n > CONFIRM_ABOVE and not args.yes:
        raise ConfigError(f'{n} runs is more than {CONFIRM_ABOVE}: add --yes to run them')
    out = Path(args.out)
    claim_out_dir(out, SWEEP_FILES)  # refused before anything runs
    results_file = out / SWEEP_FILES[2]
    try:
        with tqdm(total=n, desc=f'sweep {spec.name}', unit='run') as bar:
            results = run_sweep(spec, workers=workers, progress=bar.update,
                                scheduler=args.scheduler, results=results_file,
                                resume=args.resume)
    except SweepInterrupted as exc:  # the workers are gone; keep what is finished
        what = 'nothing written'
        if exc.results:
            md, png = write_sweep(spec, exc.results, out, note=f'Interrupted: {exc}.')
            what = (f'wrote {md} and {png}; the same command with --resume runs only the '
                    f'rest ({results_file} has the runs done)')
        print(f'ethd sweep: interrupted, {exc}: {what}', file=sys.stderr)
        return 128 + _stopped_by['signal']
    md, png = write_sweep(spec, results, out)
    print(md.read_text())
    print(f'wrote {md} and {png}')
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    from ethd_view.app import main as view
    return view(args.rest)


def _deployment_arg(p: argparse.ArgumentParser) -> None:
    from ethd_bringup.nodes import DEPLOYMENTS, SEPARATE_MIN_CORES
    p.add_argument('--deployment', choices=DEPLOYMENTS, default='auto',
                   help='the four processing nodes in a process each (separate) or in one '
                        f'(composed); auto: composed below {SEPARATE_MIN_CORES} cores')


def _profile_arg(p: argparse.ArgumentParser) -> None:
    from ethd_sim.profiles import profile_names
    p.add_argument('--profile', choices=profile_names(), default=None,
                   help='hardware profile (ethd_sim.profiles): its keys go under the '
                        "scenario file's, which go under --set; default: the scenario's own "
                        "'profile' key, else default")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser."""
    p = argparse.ArgumentParser(prog='ethd', description='ETHD control stack tools')
    sub = p.add_subparsers(dest='cmd', required=True)
    e = sub.add_parser('experiment', help="run scenarios (the paper's Figs 9-12)")
    mode = e.add_mutually_exclusive_group()
    mode.add_argument('--headless', action='store_true', help='run the cores in one process')
    mode.add_argument('--lockstep', action='store_true',
                      help='through the node graph on sim time (default)')
    mode.add_argument('--realtime', action='store_true', help='through the graph, wall clock')
    e.add_argument('--all', action='store_true', help='the four paper scenarios')
    e.add_argument('--group', choices=('paper', '2d'),
                   help="a named group: 'paper' (as --all) or '2d' (the contact-in-2-D eight)")
    e.add_argument('scenario', nargs='*', help='scenario names or YAML files')
    e.add_argument('--out', required=True, help='output directory')
    e.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='override a scenario value (dotted key), repeatable')
    e.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    _profile_arg(e)
    e.add_argument('--compare-headless', action='store_true',
                   help='also run headless and report the largest differences')
    e.add_argument('--namespace', default='', metavar='NS',
                   help='run the graph in this ROS namespace (every process with -r __ns:=NS)')
    _deployment_arg(e)
    e.set_defaults(func=_cmd_experiment)
    u = sub.add_parser('up', help='run one scenario through the node graph and record it')
    u.add_argument('scenario', nargs='?', help='scenario name or YAML (--interactive: '
                   "default the paper's wall, 'interactive')")
    um = u.add_mutually_exclusive_group()
    um.add_argument('--lockstep', action='store_true', help='sim time, step by step (default)')
    um.add_argument('--realtime', action='store_true', help='wall clock')
    u.add_argument('--interactive', action='store_true',
                   help='the finger target from ethd/operator_target (ethd teleop) and '
                        '/clicked_point, until Ctrl-C (real time unless --lockstep)')
    u.add_argument('--out', required=True, help='output directory')
    u.add_argument('--set', action='append', default=[], metavar='KEY=VALUE')
    u.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    _profile_arg(u)
    u.add_argument('--namespace', default='', metavar='NS',
                   help='run the graph in this ROS namespace (every process with -r __ns:=NS)')
    _deployment_arg(u)
    u.add_argument('--drive', choices=('topics', 'canopen'), default='topics',
                   help="the motors: the sim's topics (default) or CiA 402 drives over "
                        'CANopen (real time; the emulated drives unless the device file names '
                        'a real bus)')
    u.add_argument('--device-file', metavar='FILE', default=None,
                   help='with --drive canopen: the device file (default: the bundled '
                        'emulated device)')
    u.set_defaults(func=_cmd_up)
    dr = sub.add_parser('drive', help='the CiA 402 drives of a device file: calibrate')
    dr.add_argument('action', choices=('calibrate',))
    dr.add_argument('--device-file', metavar='FILE', default=None,
                    help='the device file (default: the bundled emulated device)')
    dr.add_argument('--pose', metavar='Q1,Q2', default=None,
                    help="rad: the pose the device is held in (default: the file's "
                         'calibration.pose)')
    dr.add_argument('--write', action='store_true',
                    help='write the offsets into the device file (FILE.bak kept)')
    dr.add_argument('--port', type=int, default=0,
                    help="udp_loopback's port (0: the device file's)")
    dr.set_defaults(func=_cmd_drive)
    rp = sub.add_parser('report', help='the metrics table: paper / paper profile / default '
                        'profile, from two experiment directories')
    rp.add_argument('--paper-profile', required=True, metavar='DIR',
                    help='an experiment directory run with --profile paper')
    rp.add_argument('--default-profile', required=True, metavar='DIR',
                    help='an experiment directory run with the default profile')
    rp.add_argument('--out', required=True, metavar='FILE', help='the markdown table')
    rp.set_defaults(func=_cmd_report)
    te = sub.add_parser('teleop', help="the operator's finger target from the keyboard "
                        '(an interactive sim)')
    from ethd_tools.teleop import add_arguments as teleop_arguments
    teleop_arguments(te)
    te.set_defaults(func=_cmd_teleop)
    pa = sub.add_parser('param', help='get/set/list/describe/dump parameters of a node')
    pa.add_argument('action', choices=('get', 'set', 'list', 'describe', 'dump'))
    pa.add_argument('node')
    pa.add_argument('rest', nargs='*')
    pa.add_argument('--timeout', type=float, default=5.0)
    pa.set_defaults(func=_cmd_param)
    a = sub.add_parser('analyze', help='metrics and figures from bags')
    a.add_argument('bag', nargs='+')
    a.add_argument('--out', default='analysis')
    a.add_argument('--rerun', action='append', default=[], metavar='KEY=VALUE',
                   help='also feed the recorded scans and joint states through the estimator '
                        'and controller with this scenario override (repeatable), e.g. '
                        'controller.mode=switch, estimator.method=circle_fit')
    a.set_defaults(func=_cmd_analyze)
    b = sub.add_parser('bag', help='bag tools: info BAG | record ARGS | play ARGS')
    b.add_argument('bag_cmd', choices=('info', 'record', 'play'))
    b.add_argument('rest', nargs=argparse.REMAINDER)
    b.set_defaults(func=_cmd_bag)
    r = sub.add_parser('run', help='run a package executable (like ros2 run)')
    r.add_argument('pkg')
    r.add_argument('exe')
    r.add_argument('args', nargs=argparse.REMAINDER)
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser('smoke', help='start every node, check the graph, stop them')
    s.add_argument('--timeout', type=float, default=20.0)
    s.set_defaults(func=_cmd_smoke)
    be = sub.add_parser('bench', help='speed of the headless runner, bags, recorder')
    be.add_argument('--realtime', action='store_true',
                    help='instead: the real-time graph (rate, jitter, latency, losses, CPU)')
    be.add_argument('--duration', type=float, default=30.0, metavar='S',
                    help='with --realtime: seconds of each real-time run (default 30)')
    be.add_argument('--levers', action='store_true',
                    help='with --realtime: every lever one at a time, baseline to candidate')
    be.add_argument('--json', metavar='FILE', help='with --realtime: also write the report')
    be.set_defaults(func=_cmd_bench)
    so = sub.add_parser('soak', help='a long real-time run: the benchmark figures every minute')
    so.add_argument('--minutes', type=float, default=10.0)
    so.add_argument('--out', help='keep the run (bag, logs) here (default: a temporary dir)')
    so.add_argument('--json', metavar='FILE', help='also write the report')
    so.add_argument('--faults', action='store_true',
                    help='inject faults on a schedule (estimator killed and hung, bad '
                    'messages, a CPU hog) and report per fault what the controller did')
    from ethd_tools.soak_faults import DEFAULT_DEPLOYMENT, DEPLOYMENTS
    so.add_argument('--deployment', choices=tuple(DEPLOYMENTS), default=None,
                    help='with --faults: the graph soaked (default '
                    f'{DEFAULT_DEPLOYMENT}: composed, the estimator in a process of its own; '
                    'composed: the four nodes in one process, which the estimator faults '
                    'hit; separate: a process per node)')
    so.set_defaults(func=_cmd_soak)
    sw = sub.add_parser('sweep', help='a grid of headless runs: the paper claims per point')
    sw.add_argument('grid', nargs='?', metavar='KEY=V1,V2,...',
                    help='scenario key (dotted, or approach_speed, release_speed) and its values')
    sw.add_argument('--named', metavar='NAME',
                    help='a bundled sweep (finger_radius, approach_speed, delay_margin), a '
                    'sweep YAML, or zwidth (the K_e x B_e stability map) / radius_estimate (figs '
                    '10-11 with the radius estimated)')
    sw.add_argument('--law', metavar='LAWS', help='comma-separated laws (default both)')
    sw.add_argument('--out', default='sweep', help='output directory (sweep.md, sweep.png)')
    sw.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                    help='a fixed scenario override for every run, repeatable')
    sw.add_argument('--workers', type=int, default=None,
                    help='processes (default: os.cpu_count())')
    sw.add_argument('--yes', action='store_true',
                    help='run a grid of more than 1,000 runs (refused without it)')
    sw.add_argument('--scheduler', metavar='tcp://HOST:PORT',
                    help='run the grid on this Dask cluster (dask scheduler, dask worker) '
                    'instead of the local pool')
    sw.add_argument('--resume', action='store_true',
                    help="keep the runs already in --out's sweep_results.jsonl, run the rest")
    _profile_arg(sw)
    sw.set_defaults(func=_cmd_sweep)
    # its options are ethd_view's own (ethd view --help): '+' as prefix hands '--x' over as is
    v = sub.add_parser('view', help='live view of the graph (or of a bag): scene, ring, finger, '
                       'forces, F_t, F_e, beta/S, status', add_help=False, prefix_chars='+')
    v.add_argument('rest', nargs=argparse.REMAINDER, help='[BAG] [options]: ethd view --help')
    v.set_defaults(func=_cmd_view)
    return p


def _check_namespace(args: argparse.Namespace) -> None:
    """
    Refuse a ``--namespace`` that is not a ROS namespace before anything starts.

    :raises ConfigError: naming it and what a namespace may hold.
    """
    ns = getattr(args, 'namespace', None)
    if ns:
        from ethd_bag.schema import normalise_namespace
        from ethd_device.errors import ConfigError
        try:
            normalise_namespace(ns)
        except ConfigError:
            raise ConfigError(f"--namespace {ns!r}: not a ROS namespace: expected names of "
                              "letters, digits and '_', each starting with a letter or '_', "
                              "separated by single '/', e.g. /left") from None


#: the last stopping signal seen (SIGINT, SIGTERM, SIGHUP): the exit code is 128 + it
_stopped_by: dict[str, int] = {'signal': signal.SIGINT}


def _stop_on_signal(signum: int, _frame: object) -> None:
    """SIGINT / SIGTERM / SIGHUP: leave the command through KeyboardInterrupt (clean-up runs)."""
    _stopped_by['signal'] = signum
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """
    Entry point; errors of the project print one line and exit 2.

    A graph run that failed (no valid tick, its topics mixed with another source's) exits 1.

    SIGINT (Ctrl-C), SIGTERM (a process manager, ``timeout``) and SIGHUP (a closed terminal;
    not under ``nohup``) stop a command the same way: what it started is stopped, what is
    finished is kept, and the exit code is 130 (SIGINT), 143 (SIGTERM) or 129 (SIGHUP).
    """
    args = build_parser().parse_args(argv)
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        if sig != signal.SIGHUP or signal.getsignal(sig) != signal.SIG_IGN:  # (nohup)
            signal.signal(sig, _stop_on_signal)
    try:
        _check_namespace(args)
        return args.func(args)
    except EthdError as exc:
        from ethd_bringup.graph_run import Interrupted
        if isinstance(exc, Interrupted):
            print(f'ethd {args.cmd}: {exc}', file=sys.stderr)
            return 128 + _stopped_by['signal']
        print(f'ethd {args.cmd}: error: {exc}', file=sys.stderr)
        return getattr(exc, 'exit_code', 2)  # 1: a run that failed (no valid tick, mixed)
    except KeyboardInterrupt:
        print(f'ethd {args.cmd}: interrupted', file=sys.stderr)
        return 128 + _stopped_by['signal']
    except OSError as exc:  # a read-only or full file system, a missing file
        print(f'ethd {args.cmd}: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
