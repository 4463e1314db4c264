"""The paper's four experiments reproduce its findings, measured from the recorded bags."""

import json

import numpy as np


def test_results_layout(paper_runs):
    out, runs = paper_runs
    for name in runs:
        d = out / name
        assert (d / 'bag' / 'metadata.yaml').is_file()
        assert (d / 'figure.png').stat().st_size > 10_000
        m = json.loads((d / 'metrics.json').read_text())
        assert m['scenario'] == name


def test_fig12_smooth_single_contact_at_wall_no_peaks(paper_runs):
    m, rec = paper_runs[1]['fig12_smooth']
    assert m['mode'] == 'smooth'
    assert m['touch_cycles_before_steady'] == 1 and m['release_cycles_after_steady'] == 0
    assert abs(m['wall_gap_at_first_touch_mm']) < 1.0
    assert m['parasitic_force_n'] == 0.0
    assert m['ft_peak_transition_n'] < 0.5
    # the ring waits at the wall: its avatar periphery never goes > 1.5 mm past the wall
    # before the finger touches it
    assert np.nanmin(rec.columns['d_r']) > -0.012


def test_fig09_switch_works_with_overshoots(paper_runs):
    m, _ = paper_runs[1]['fig09_switch']
    m12, _ = paper_runs[1]['fig12_smooth']
    assert m['touch_cycles_before_steady'] == 1
    assert abs(m['wall_gap_at_first_touch_mm']) < 1.0
    # the switch law's F_t peaks at the transitions, the smooth law's stays low (1.8x with the
    # literature operator of the default profile; it was 2.5x with the earlier guessed one)
    assert m['ft_peak_transition_n'] > 1.5 * m12['ft_peak_transition_n']
    # with the literature operator (0.55 kg arm) the force overshoots at contact and release
    # are the same for both laws (0.78 / 0.20 N): they no longer tell the laws apart (issue 11)
    assert m['overshoot_contact_n'] > 0.3 and m['overshoot_release_n'] > 0.1


def test_fig10_over_estimate_fe_before_touch_and_bumps(paper_runs):
    m, _ = paper_runs[1]['fig10_switch_over']
    assert not m['touching_at_fe_on']
    assert m['wall_gap_at_fe_on_mm'] > 2.0          # F_e while still mm from the wall
    assert m['touch_cycles_before_steady'] >= 2      # the ring backs into the finger


def test_fig11_under_estimate_two_layers(paper_runs):
    m, _ = paper_runs[1]['fig11_switch_under']
    assert m['parasitic_force_n'] > 0.5             # pressed by tracking force only
    assert m['layer_depth_mm'] > 3.0                # F_e engages mm deeper (~4.5)
    assert m['touching_at_fe_on']


def test_free_space_tracking_never_touches(paper_runs):
    for m, _ in paper_runs[1].values():
        assert m['min_clearance_free_mm'] > 0.0
        assert m['tracking_error_rms_mm'] < 1.0


def test_every_controller_parameter_reaches_the_node():
    """Every controller key of a scenario becomes a node parameter (else graph != headless)."""
    from dataclasses import fields

    from ethd_bringup.graph_params import node_parameters
    from ethd_controller.controller import ControllerParams
    from ethd_controller.controller_node import PARAMS
    from ethd_sim.scenario import load_scenario
    scn = load_scenario('fig10_switch_over', ['controller.finger_radius_source=estimated',
                                              'controller.timing_margin=2.0'])
    ctl = node_parameters(scn, 'scenario.yaml', 'lockstep')['ethd_controller']
    assert set(ctl) <= {p.name for p in PARAMS}
    expected = {'control_mode' if f.name == 'mode' else f.name
                for f in fields(ControllerParams) if f.name != 'dt'}
    assert expected <= set(ctl)
    assert ctl['finger_radius_source'] == 'estimated' and ctl['timing_margin'] == 2.0
