"""Hardware profiles: the bundles, their order of application, ranges; the findings headless."""

from __future__ import annotations

import numpy as np
import pytest

from ethd_analysis.metrics import compute_metrics
from ethd_device.errors import ConfigError
from ethd_device.ring_sensors import RingSensors
from ethd_estimator.estimator import EstimatorConfig, FingerEstimator
from ethd_sim.headless import run
from ethd_sim.profiles import PAPER_WHY, PROFILES, merge_under, profile_data
from ethd_sim.scenario import RANGES, load_scenario


def test_every_paper_key_has_a_reason_and_is_a_scenario_key() -> None:
    assert set(PAPER_WHY) == set(PROFILES['paper'])
    assert PROFILES['default'] == {}
    scn = load_scenario('fig09_switch', ['profile=paper'])
    assert scn.estimator.method == 'polygon' and scn.estimator.frame == 'ring'
    assert scn.controller.tracking_frame == 'relative'
    assert scn.controller.derivative == 'difference'
    assert scn.sensor_noise_scale == PROFILES['paper']['sensors.noise_scale']
    assert scn.sensor_latency == PROFILES['paper']['sensors.latency']
    for key, value in PROFILES['paper'].items():
        if key in RANGES:
            lo, hi = RANGES[key]
            assert lo <= value <= hi


def test_order_profile_under_file_under_set() -> None:
    # the file's own key beats the profile's, --set beats both
    nested = profile_data('paper')
    assert nested['estimator']['method'] == 'polygon'
    merged = merge_under(nested, {'estimator': {'method': 'circle_fit'}})
    assert merged['estimator'] == {'method': 'circle_fit', 'frame': 'ring'}
    scn = load_scenario('fig09_switch', ['profile=paper', 'sensors.latency=0.002'])
    assert scn.sensor_latency == 0.002 and scn.estimator.method == 'polygon'
    assert load_scenario('fig09_switch').estimator.frame == 'base'


def test_bad_profile_and_ranges_refused() -> None:
    with pytest.raises(ConfigError, match='profile'):
        load_scenario('fig09_switch', ['profile=fancy'])
    with pytest.raises(ConfigError, match='sensors.latency'):
        load_scenario('fig09_switch', ['sensors.latency=0.5'])
    with pytest.raises(ConfigError, match='sensors.noise_scale'):
        load_scenario('fig09_switch', ['sensors.noise_scale=-1'])
    with pytest.raises(ConfigError, match='tracking_frame'):
        load_scenario('fig09_switch', ['controller.tracking_frame=sideways'])
    with pytest.raises(ConfigError, match='frame'):
        load_scenario('fig09_switch', ['estimator.frame=world'])
    with pytest.raises(ConfigError, match='derivative'):
        load_scenario('fig09_switch', ['controller.derivative=guess'])
    with pytest.raises(ConfigError, match='derivative_filter_hz'):
        load_scenario('fig09_switch', ['controller.derivative_filter_hz=0'])


def test_paper_noise_gives_the_papers_centre_precision() -> None:
    """+-0.3 mm: the 95th percentile of the polygon centre's noise, finger clear of the ring."""
    rs, rng = RingSensors(), np.random.default_rng(3)
    est = FingerEstimator(EstimatorConfig(method='polygon'))
    scale = PROFILES['paper']['sensors.noise_scale']
    errs = []
    for _ in range(400):
        off = tuple(rng.uniform(-0.0025, 0.0025, 2))
        e = est.centre(rs.read(off, 0.0075, rng, scale), rs.angles)
        e0 = est.centre(rs.read(off, 0.0075, None), rs.angles)
        errs.append(np.hypot(e.x - e0.x, e.y - e0.y))
    assert 0.2e-3 < np.percentile(errs, 95) < 0.4e-3


@pytest.fixture(scope='module')
def runs() -> dict[tuple[str, str], dict]:
    out = {}
    for profile in ('default', 'paper'):
        for name in ('fig09_switch', 'fig10_switch_over', 'fig11_switch_under',
                     'fig12_smooth'):
            out[profile, name] = compute_metrics(
                run(load_scenario(name, [f'profile={profile}'])).ticks)
    return out


def test_default_profile_findings(runs: dict) -> None:
    m = {n: runs['default', n] for _, n in runs if _ == 'default'}
    assert m['fig09_switch']['touch_cycles_before_steady'] == 1
    assert m['fig10_switch_over']['touch_cycles_before_steady'] >= 2   # repeated bumps
    assert not m['fig10_switch_over']['touching_at_fe_on']
    assert abs(m['fig11_switch_under']['layer_depth_mm'] - 4.5) < 1.0  # two layers
    assert m['fig11_switch_under']['parasitic_force_n'] > 0.5
    smooth = m['fig12_smooth']
    assert smooth['fe_steady_ripple_n'] < 0.03                         # the ripple bound
    assert smooth['fe_over_steady_n'] < 0.3
    assert smooth['ft_peak_transition_n'] <= smooth['ft_free_peak_n'] + 0.1


def test_paper_profile_findings(runs: dict) -> None:
    m = {n: runs['paper', n] for _, n in runs if _ == 'paper'}
    ft_free = m['fig09_switch']['ft_free_peak_n']                      # F_t oscillates,
    assert 1.0 <= ft_free <= 1.5                                       # "up to 1.5 N"
    assert ft_free > 2.0 * runs['default', 'fig09_switch']['ft_free_peak_n']
    assert m['fig10_switch_over']['touch_cycles_before_steady'] >= 3   # repeated bumps
    assert not m['fig10_switch_over']['touching_at_fe_on']             # F_e before the touch
    assert abs(m['fig11_switch_under']['layer_depth_mm'] - 4.5) < 1.0  # R_f,true - R_f
    smooth = m['fig12_smooth']
    assert smooth['fe_over_steady_n'] < 0.3                            # no F_e peak
    assert smooth['ft_peak_transition_n'] <= smooth['ft_free_peak_n'] + 0.1  # no F_t peak
    assert smooth['fe_steady_ripple_n'] < 0.5 * m['fig09_switch']['fe_steady_ripple_n']


@pytest.mark.xfail(reason='not reached with the paper profile (README, "Profiles": by how '
                          'much and why)', strict=True)
def test_paper_profile_findings_not_reached(runs: dict) -> None:
    m = {n: runs['paper', n] for _, n in runs if _ == 'paper'}
    assert 2.0 <= m['fig09_switch']['overshoot_contact_n'] <= 4.0
    assert 2.0 <= m['fig09_switch']['overshoot_release_n'] <= 4.0


def test_paper_profile_bumps_come_with_a_slow_approach() -> None:
    """
    With the paper profile, fig10's bumps come with a slow approach.

    fig10's repeated bumps (the paper's mechanism: F_e before the touch, the ring backs into
    the finger, tracking resumes, and so on) show with the paper profile when the finger
    comes in slowly: up to fig09's 0.083 m/s, and a single contact at 0.15 m/s (README,
    "Profiles").
    """
    from ethd_analysis.sweep import GridPoint, point_scenario
    base = ('controller.mode=switch', 'profile=paper', 'controller.finger_radius=0.011')
    touches = {}
    for speed in (0.03, 0.15):
        point = GridPoint('switch', speed, 'fig09_switch', base, (('approach_speed', speed),))
        touches[speed] = compute_metrics(run(point_scenario(point)).ticks)[
            'touch_cycles_before_steady']
    assert touches[0.03] >= 2
    assert touches[0.15] < touches[0.03]


def to_and_fro(speed: float, strokes: int = 4) -> list[str]:
    """
    Overrides: the finger to and fro over 75 mm in free space (no object within reach).

    :param speed: m/s, the peak speed of each minimum-jerk stroke; 0.2 s rests between them.
    """
    dur = 1.875 * 0.075 / speed
    pts, t = [[0.0, -0.03, 0.42], [0.3, -0.03, 0.42]], 0.3
    for k in range(strokes):
        x = 0.045 if k % 2 == 0 else -0.03
        pts += [[round(t + dur, 4), x, 0.42], [round(t + dur + 0.2, 4), x, 0.42]]
        t += dur + 0.2
    far = '[{id: wall, type: half_plane, point: [0.5, 0.0], normal: [-1.0, 0.0]}]'
    return ['trajectory=' + str(pts).replace(' ', ''), f'duration={t + 0.3:.3f}',
            f'scene.objects={far}']


def _free_run(speed: float, extra: list[str]) -> tuple[float, float]:
    """(peak ring-on-finger force, peak |F_t|) in N, paper profile, fig09's switch law."""
    c = run(load_scenario('fig09_switch', ['profile=paper', *to_and_fro(speed), *extra])).ticks
    return (float(np.hypot(c['fc_x'], c['fc_y']).max()),
            float(np.hypot(c['ft_x'], c['ft_y']).max()))


def test_paper_gains_track_in_free_space_and_are_the_maximum() -> None:
    """
    The paper's gains track in free space, and they are the maximum that does.

    Stated: they are "the maximum values guaranteeing the robot stability in free space,
    allowing for a finger tracking at speeds up to 0.45 m/s", F_t "up to 1.5 N" there. With
    the paper profile the ring follows a finger moving to and fro at 0.15 and 0.45 m/s
    without touching it (measured: F_t 1.4-1.6 N), and 1.5 times the gains do not track (the
    ring collides with the finger: 12 N measured at 0.3 m/s), nor do the paper's gains with
    two ticks of transport delay (54-60 N); one tick tracks with F_t at 1.7-1.8 N, over the
    stated 1.5 N: why the profile models none.
    """
    for speed in (0.15, 0.45):
        touch, ft = _free_run(speed, [])
        assert touch == 0.0 and ft < 2.0, (speed, touch, ft)
    over = ['controller.k_t=[30.0,22.5]', 'controller.b_t=[0.975,0.45]']
    late = ['sensors.latency=0.002']
    lifted = ['controller.force_limit=100']  # the loop's own stability, not the force bound's
    touch, _ = _free_run(0.3, over + lifted)
    assert touch > 5.0
    touch, _ = _free_run(0.3, late + lifted)
    assert touch > 5.0
    # with the default force limit (8 N) the same unstable loops stay off the finger, or nearly
    # (measured: 0 N and 2.1 N against 12 N and 43 N)
    for extra in (over, late):
        touch, _ = _free_run(0.3, extra)
        assert touch < 4.0, (extra, touch)
