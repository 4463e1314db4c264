"""
Sweeps: grid expansion, approach speed, a short sweep's table and figure, a resumed sweep.

The results file keeps each finished run; ``resume`` runs only the missing points.
"""

from __future__ import annotations

import math

import pytest

from ethd_analysis.sweep import (
    SweepSpec,
    expand_grid,
    load_sweep,
    named_sweeps,
    parse_assignment,
    point_scenario,
    run_sweep,
    set_approach_speed,
    set_release_speed,
    sweep_table,
    write_sweep,
)
from ethd_device.errors import ConfigError


def test_parse_assignment():
    assert parse_assignment('finger.radius=0.005, 0.0075,0.01') == (
        'finger.radius', (0.005, 0.0075, 0.01))
    with pytest.raises(ConfigError):
        parse_assignment('finger.radius')
    with pytest.raises(ConfigError):
        parse_assignment('finger.radius=0.005,,0.01')


def test_grid_is_laws_times_values_with_fixed_overrides():
    spec = SweepSpec('finger.radius', (0.005, 0.01), ('switch', 'smooth'), ('duration=1',),
                     {'switch': ('controller.finger_radius=0.0075',)})
    grid = expand_grid(spec)
    assert [(g.law, g.value) for g in grid] == [('switch', 0.005), ('switch', 0.01),
                                                ('smooth', 0.005), ('smooth', 0.01)]
    assert grid[0].scenario == 'fig09_switch' and grid[2].scenario == 'fig12_smooth'
    assert grid[1].overrides == ('controller.mode=switch', 'duration=1',
                                 'controller.finger_radius=0.0075', 'finger.radius=0.01')
    assert grid[3].overrides[-1] == 'finger.radius=0.01'
    scn = point_scenario(grid[1])
    assert scn.finger.radius == 0.01 and scn.controller.finger_radius == 0.0075
    assert scn.duration == 1.0


def test_bad_law_rejected():
    with pytest.raises(ConfigError):
        expand_grid(SweepSpec('finger.radius', (0.005,), ('fuzzy',)))


def test_approach_speed_rescales_the_approach_segment():
    data = {'duration': 4.5, 'trajectory': [[0.0, -0.03, 0.42], [0.3, -0.03, 0.42],
                                            [2.0, 0.045, 0.42], [2.6, 0.045, 0.42]]}
    set_approach_speed(data, 0.45)
    seg = data['trajectory'][2][0] - data['trajectory'][1][0]
    assert seg == pytest.approx(1.875 * 0.075 / 0.45)
    assert data['trajectory'][3][0] - data['trajectory'][2][0] == pytest.approx(0.6)
    assert data['duration'] == pytest.approx(4.5 + seg - 1.7)
    grid = expand_grid(SweepSpec('approach_speed', (0.45,), ('smooth',)))
    scn = point_scenario(grid[0])
    peak = max(math.hypot(*scn.trajectory.at(0.3 + k * 1e-3)[2:]) for k in range(400))
    assert peak == pytest.approx(0.45, rel=1e-3)
    with pytest.raises(ConfigError):
        set_approach_speed(data, 0.0)


def test_release_speed_rescales_the_last_moving_segment():
    data = {'duration': 4.5, 'trajectory': [[0.0, -0.03, 0.42], [0.3, -0.03, 0.42],
                                            [2.0, 0.045, 0.42], [2.6, 0.045, 0.42],
                                            [4.2, -0.03, 0.42]]}
    set_release_speed(data, 0.25)
    times = [w[0] for w in data['trajectory']]
    assert times[:4] == [0.0, 0.3, 2.0, 2.6]  # the approach and the push untouched
    seg = times[4] - times[3]
    assert seg == pytest.approx(1.875 * 0.075 / 0.25)
    assert data['duration'] == pytest.approx(4.5 + seg - 1.6)
    grid = expand_grid(SweepSpec('release_speed', (0.25,), ('switch',)))
    scn = point_scenario(grid[0])
    peak = max(math.hypot(*scn.trajectory.at(2.6 + k * 1e-3)[2:]) for k in range(700))
    assert peak == pytest.approx(0.25, rel=1e-3)
    with pytest.raises(ConfigError, match='release_speed'):
        set_release_speed(data, -1.0)
    with pytest.raises(ConfigError, match='never moves'):
        set_release_speed({'trajectory': [[0.0, 0.0, 0.4], [1.0, 0.0, 0.4]]}, 0.1)


def test_named_sweeps_load():
    assert {'finger_radius', 'approach_speed'} <= set(named_sweeps())
    fr = load_sweep('finger_radius')
    assert fr.key == 'finger.radius' and min(fr.values) == 0.004 and max(fr.values) == 0.011
    assert fr.law_sets['switch'] == ('controller.finger_radius=0.0075',)
    assert max(load_sweep('approach_speed').values) == 0.45
    expand_grid(fr)
    for p in expand_grid(load_sweep('approach_speed')):
        point_scenario(p)


def test_two_point_sweep_runs_and_writes_both_files(tmp_path):
    spec = SweepSpec('finger.radius', (0.006, 0.009), ('smooth',), ('duration=0.2',),
                     name='short')
    done = []
    results = run_sweep(spec, workers=2, progress=done.append)
    assert len(results) == 2 and len(done) == 2
    assert [r['value'] for r in results] == [0.006, 0.009]
    md, png = write_sweep(spec, results, tmp_path / 'out')
    text = md.read_text()
    assert '| smooth | 0.006 |' in text and 'F_e steady ripple' in text
    assert png.stat().st_size > 5_000


def test_resume_runs_only_the_points_missing_from_the_results_file(tmp_path):
    spec = SweepSpec('finger.radius', (0.006, 0.008, 0.010), ('switch',), ('duration=0.5',),
                     name='short')
    file = tmp_path / 'sweep_results.jsonl'
    full = run_sweep(spec, workers=1, results=file)
    lines = file.read_text().splitlines()
    assert len(lines) == 3
    # a sweep stopped after its first run, killed while writing the second line
    file.write_text(lines[0] + '\n' + lines[1][:25])
    ran = []
    resumed = run_sweep(spec, workers=1, progress=ran.append, results=file, resume=True)
    assert ran == [1, 1, 1]   # one resumed (reported at once), two run
    assert sweep_table(spec, resumed) == sweep_table(spec, full)
    assert len([ln for ln in file.read_text().splitlines() if ln.endswith('}}')]) == 3
    # without resume the file starts afresh
    run_sweep(SweepSpec('finger.radius', (0.006,), ('switch',), ('duration=0.5',)),
              workers=1, results=file)
    assert len(file.read_text().splitlines()) == 1


def test_results_file_keeps_floats_nan_and_the_point(tmp_path):
    import numpy as np

    from ethd_analysis.sweep_results import ResultsFile
    points = expand_grid(SweepSpec('finger.radius', (0.006, 0.007), ('smooth',)))
    f = ResultsFile(tmp_path / 'r.jsonl')
    f.add(points[1], {'a': 0.1 + 0.2, 'b': math.nan, 'c': np.float64(1 / 3), 'd': None,
                      'e': np.int64(4), 'law': 'smooth', 'value': 0.007})
    got = f.load(points)
    assert list(got) == [1]
    m = got[1]
    assert m['a'] == 0.1 + 0.2 and math.isnan(m['b']) and m['c'] == 1 / 3 and m['d'] is None
    assert m['e'] == 4 and m['value'] == 0.007
    assert f.load(expand_grid(SweepSpec('finger.radius', (0.007,), ('switch',)))) == {}
