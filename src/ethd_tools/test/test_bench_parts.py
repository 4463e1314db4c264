"""``ethd bench``'s split of the headless step: every part measured, the split adds up."""

from ethd_sim.headless import run
from ethd_sim.scenario import load_scenario
from ethd_tools.bench_parts import PARTS, part_times


def test_every_part_is_timed_and_the_parts_add_up_to_the_total():
    scn = load_scenario('fig12_smooth', ['duration=0.3'])
    r = part_times(scn, repeats=1)
    assert set(r['parts']) == {*PARTS, 'loop'}
    for part, v in r['parts'].items():
        assert v['s'] > 0.0, part          # each wrapper was on the path the runner takes
    total = sum(v['s'] for v in r['parts'].values())
    assert abs(total - r['total_s']) < 0.01 * r['total_s'] + 1e-3
    assert abs(sum(v['share'] for v in r['parts'].values()) - 1.0) < 0.01


def test_the_wrappers_are_gone_after_the_measurement():
    before = {(o, n): getattr(o, n) for targets in PARTS.values() for o, n in targets}
    part_times(load_scenario('fig12_smooth', ['duration=0.1']), repeats=1)
    assert all(getattr(o, n) is fn for (o, n), fn in before.items())
    assert run(load_scenario('fig12_smooth', ['duration=0.1'])).ticks['t'].size == 101
