"""Lockstep runs of the four paper scenarios through the graph reproduce the headless runner."""

import math

import pytest

from ethd_analysis.report import MATCH_TOLERANCE, compare_runs
from ethd_bringup.experiment import run_graph
from ethd_sim.scenario import PAPER_SCENARIOS


@pytest.fixture(scope='module')
def graph_runs(tmp_path_factory):
    out = tmp_path_factory.mktemp('graph')
    return {name: run_graph(name, out, [], 'mcap', 'lockstep') for name in PAPER_SCENARIOS}


@pytest.mark.parametrize('name', PAPER_SCENARIOS)
def test_every_step_matches_headless(graph_runs, paper_runs, name):
    _, headless = paper_runs
    metrics, rec, _ = graph_runs[name]
    ref_metrics, ref = headless[name]
    c = compare_runs(rec, ref.columns)
    assert c['steps'] == c['steps_ref'] == 4501
    for key in ('max_ring_m', 'max_true_m', 'max_ctl_f_m'):
        assert c[key] < MATCH_TOLERANCE, (key, c)
    for key, value in ref_metrics.items():
        got = metrics[key]
        if isinstance(value, float) and math.isnan(value):
            assert math.isnan(got), key
        elif isinstance(value, (str, bool)) or value is None:
            assert got == value, key
        else:
            assert got == pytest.approx(value, rel=1e-9, abs=1e-12), key
    # the graph's bag holds every topic at its count, plus /clock and the markers
    assert rec.counts['/ethd/proximity'] == 1351
    for topic in ('/joint_states', '/ethd/finger', '/ethd/contact', '/ethd/controller_state',
                  '/ethd/joint_torques', '/ethd/finger_truth', '/clock'):
        assert rec.counts[topic] == 4501, topic
