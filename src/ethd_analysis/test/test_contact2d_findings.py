"""The contact-in-2-D scenarios headless, both laws: the findings (not exact numbers)."""

from concurrent.futures import ProcessPoolExecutor
import os

import pytest

from ethd_sim.contact2d import CONTACT2D_SCENARIOS

UNBLENDED = ('corner_switch', ('scene.blend_radius=0',))


def _metrics(job):
    from ethd_analysis.contact2d import contact2d_metrics
    from ethd_analysis.metrics import compute_metrics
    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    name, sets = job
    log = run(load_scenario(name, list(sets)))
    return {**compute_metrics(log.ticks), **contact2d_metrics(log.ticks)}


@pytest.fixture(scope='module')
def runs():
    jobs = [(n, ()) for n in CONTACT2D_SCENARIOS] + [UNBLENDED]
    with ProcessPoolExecutor(max_workers=min(2, os.cpu_count() or 1)) as pool:
        out = list(pool.map(_metrics, jobs))
    return dict(zip([n if not s else f'{n}_unblended' for n, s in jobs], out))


def test_every_scenario_slides_without_saturation(runs):
    for name in CONTACT2D_SCENARIOS:
        m = runs[name]
        assert m['contact2d_reason'] == '', name
        assert m['slide_s'] > 1.0, name            # a real sliding phase
        assert m['contact_saturated_ticks'] == 0, name
        assert m['contact_torque_peak_nm'] < 1.0, name  # well below the 4 N.m limit
        # step 0 only: the first local scene model is in from step 1 (ethd_device.step_inputs)
        assert m['stale_ticks'] <= 1, name
        assert 0.8 < m['slide_fn_mean_n'] < 2.5, name  # the operator presses on


def test_frictionless_surfaces_push_along_the_normal(runs):
    # flat wall and both discs: the commanded force is (nearly) all normal, for both laws;
    # the switch law has no tracking force in contact, so none at all
    for base in ('slide_wall', 'disc_outside', 'disc_inside'):
        assert runs[f'{base}_switch']['slide_ftan_rms_n'] < 1e-6, base
        assert runs[f'{base}_smooth']['slide_ftan_rms_n'] < 0.05, base
        for law in ('switch', 'smooth'):
            m = runs[f'{base}_{law}']
            assert m['slide_ftan_rms_n'] < 0.05 * m['slide_fn_mean_n'], (base, law)
            assert m['slide_lag_rms_mm'] < 0.5, (base, law)


def test_both_laws_render_the_same_normal_force(runs):
    for base in ('slide_wall', 'disc_outside', 'disc_inside'):
        a, b = runs[f'{base}_switch'], runs[f'{base}_smooth']
        assert a['slide_fn_mean_n'] == pytest.approx(b['slide_fn_mean_n'], rel=0.05), base


def test_smooth_law_normal_force_ripples_more_while_sliding(runs):
    # the smooth law renders F_e from the ring's avatar (eq 10), which moves with the ring's
    # tracking; the switch law's F_e follows the finger estimate: steadier while sliding
    for base in ('slide_wall', 'disc_outside', 'disc_inside'):
        assert runs[f'{base}_smooth']['slide_fn_std_n'] > \
            1.3 * runs[f'{base}_switch']['slide_fn_std_n'], base


def test_corner_normal_continuous_and_no_spike(runs):
    for law in ('switch', 'smooth'):
        assert runs[f'corner_{law}']['normal_max_step_deg'] < 5.0, law
    plain, blended = runs['corner_switch_unblended'], runs['corner_switch']
    assert plain['normal_max_step_deg'] > 45.0   # nearest object wins: the jump on the bisector
    # the spike on the bisector: 1.37-1.46x the blended peak over seeds 0-3 with the estimator's
    # sensor-model fit (with the contour-point circle fit before, 1.32-1.99x: seed-dependent)
    assert plain['contact_torque_peak_nm'] > 1.3 * blended['contact_torque_peak_nm']
    assert plain['slide_fn_std_n'] > 2.0 * blended['slide_fn_std_n']
