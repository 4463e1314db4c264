"""Offline re-run: recorded scans and joint states through the cores again."""

import numpy as np
import pytest

from ethd_analysis.rerun import compare, rerun
from ethd_device.errors import ConfigError
from ethd_tools.cli import main


def test_rerun_with_the_recorded_settings_reproduces_the_torques(paper_runs):
    _, runs = paper_runs
    rec = runs['fig12_smooth'][1]
    c = compare(rec, rerun(rec, []))
    assert c['torque_nm_max'] == 0.0 and c['env_force_n_max'] == 0.0


def test_rerun_with_the_other_law_differs_where_the_laws_differ(paper_runs):
    _, runs = paper_runs
    rec = runs['fig12_smooth'][1]
    again = rerun(rec, ['controller.mode=switch'])
    c = compare(rec, again)
    assert c['torque_nm_max'] > 0.05
    assert c['env_force_peak_rerun_n'] != pytest.approx(c['env_force_peak_recorded_n'])
    assert np.isnan(again['beta']).all()  # the switch law has no beta
    assert np.isfinite(again['switch_gain']).any()


def test_rerun_needs_a_scenario_and_valid_overrides(paper_runs):
    _, runs = paper_runs
    rec = runs['fig09_switch'][1]
    with pytest.raises(ConfigError, match='expected a list of 2'):
        rerun(rec, ['controller.k_t=[1]'])
    rec.scenario, saved = None, rec.scenario
    try:
        with pytest.raises(ConfigError, match='no scenario'):
            rerun(rec, [])
    finally:
        rec.scenario = saved


def test_analyze_rerun_writes_json_and_figure(paper_runs, tmp_path):
    out, _ = paper_runs
    assert main(['analyze', str(out / 'fig11_switch_under' / 'bag'), '--out', str(tmp_path),
                 '--rerun', 'controller.finger_radius=0.0075']) == 0
    assert (tmp_path / 'fig11_switch_under' / 'rerun.json').is_file()
    assert (tmp_path / 'fig11_switch_under' / 'rerun.png').stat().st_size > 10_000
