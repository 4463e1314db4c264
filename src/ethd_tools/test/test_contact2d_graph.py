"""A contact-in-2-D scenario through the node graph (lockstep) reproduces the headless runner."""

import json
import math

import pytest

from ethd_analysis.report import MATCH_TOLERANCE, compare_runs
from ethd_bringup.experiment import run_graph, run_headless

#: the blended corner: the 2-D path (sim node), the two-object scene with its blend radius
#: (virtual environment node), the metrics and the 2-D figure; shortened to reach the corner
NAME = 'corner_smooth'
SETS = ['duration=4.0']


def test_corner_through_the_graph_matches_headless(tmp_path):
    metrics, rec, _ = run_graph(NAME, tmp_path / 'graph', SETS, 'mcap', 'lockstep')
    ref_metrics, ref, _ = run_headless(NAME, tmp_path / 'headless', SETS)
    c = compare_runs(rec, ref.columns)
    assert c['match'], c
    assert c['steps'] == c['steps_ref'] == 4001
    for key in ('max_ring_m', 'max_true_m', 'max_ctl_f_m'):
        assert c[key] < MATCH_TOLERANCE, (key, c)
    assert rec.scenario['scene']['blend_radius'] == 0.01
    assert 'path' in rec.scenario
    for key in ('slide_fn_mean_n', 'slide_fn_std_n', 'slide_ftan_rms_n', 'normal_max_step_deg',
                'track2d_rms_mm'):
        got, want = metrics[key], ref_metrics[key]
        assert want is not None and math.isfinite(want), key
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12), key
    assert metrics['normal_max_step_deg'] < 5.0      # the blended corner was reached
    assert set(rec.labels['c_object']) >= {'wall_x', 'wall_y'}
    d = tmp_path / 'graph' / NAME
    assert (d / 'figure_2d.png').is_file()
    saved = json.loads((d / 'metrics.json').read_text())
    assert saved['contact2d_reason'] == ''
