"""
The named studies of ``ethd sweep --named``: ``zwidth`` and ``radius_estimate``.

``zwidth``: the stability map of each law over a K_e x B_e grid
(:mod:`ethd_analysis.zwidth`), ``DIR/zwidth.{md,png,json}``. ``radius_estimate``: figs 10-11
with ``finger_radius_source`` fixed vs estimated and the smooth law, true radii 5-10 mm
(:mod:`ethd_analysis.radius_study`), ``DIR/radius_study.{md,png}``. Pure module: no rclpy.
"""

from __future__ import annotations

from pathlib import Path

#: the files each study writes into its ``--out`` directory
STUDY_FILES = {'zwidth': ('zwidth.md', 'zwidth.png', 'zwidth.json'),
               'radius_estimate': ('radius_study.md', 'radius_study.png')}


def run_named(name: str, out: Path, laws: str | None, sets: tuple[str, ...],
              workers: int | None, scheduler: str | None = None) -> int:
    """
    Run one named study with a progress bar; print its table.

    :param name: ``zwidth`` or ``radius_estimate``.
    :param out: output directory.
    :param laws: comma-separated laws (zwidth only; None: both).
    :param sets: scenario overrides for every run (zwidth only).
    :param workers: processes (None: os.cpu_count()).
    :param scheduler: ``tcp://HOST:PORT``: the runs on that Dask cluster instead.
    :return: 0.
    :raises ConfigError: ``workers`` < 1.
    :raises EthdError: ``out`` holds the study's files, not written by the tools.
    """
    from tqdm import tqdm

    from ethd_analysis.pool import check_workers
    from ethd_analysis.rundir import claim_out_dir
    check_workers(workers)
    claim_out_dir(out, STUDY_FILES[name])  # refused before anything runs
    if name == 'zwidth':
        from ethd_analysis import zwidth
        law_t = tuple(x.strip() for x in laws.split(',') if x.strip()) if laws else zwidth.LAWS
        points = zwidth.grid(law_t, sets=(*zwidth.MAP_SETS, *sets))
        with tqdm(total=len(points), desc='sweep zwidth', unit='run') as bar:
            res = zwidth.run_map(points, workers, bar.update, scheduler)
        md, png, js = zwidth.write_map(res, out)
        print(md.read_text())
        print(f'wrote {md}, {png} and {js}')
        return 0
    from ethd_analysis import radius_study
    n = len(radius_study.RADII) * len(radius_study.RUNS)
    with tqdm(total=n, desc='sweep radius_estimate', unit='run') as bar:
        res = radius_study.run_study(workers=workers, progress=bar.update,
                                     scheduler=scheduler)
    md, png = radius_study.write_study(res, out)
    print(md.read_text())
    print(f'wrote {md} and {png}')
    return 0
