"""The transport delay links (ethd_sim.transport_delay) and the headless runner's use of them."""

import numpy as np
import pytest

from ethd_sim.transport_delay import DelayParams, TransportDelay, steps, torque_link


def _play(link: TransportDelay, n: int) -> list:
    """The item in force at each of ``n`` steps, sending the step number at each."""
    return [link.step(k, k) for k in range(n)]


def test_no_delay_is_the_identity():
    link = TransportDelay(0, None)
    items = [object() for _ in range(50)]
    assert link.identity
    assert all(link.step(k, it) is it for k, it in enumerate(items))
    assert link.held_steps == 0 and link.pending() == 0
    ident = torque_link(DelayParams(), 0.001, seed=7)
    assert ident.identity and ident.step(0, (1.5, -2.0)) == (1.5, -2.0)


def test_a_fixed_delay_releases_each_item_exactly_that_many_steps_later():
    link = TransportDelay(3, -1)
    assert _play(link, 10) == [-1, -1, -1, 0, 1, 2, 3, 4, 5, 6]
    assert link.pending() == 3
    # seconds to whole steps of 1 ms, rounded to the nearest
    assert steps(0.006, 0.001) == 6 and steps(0.0026, 0.001) == 3 and steps(0.0004, 0.001) == 0


def test_jitter_stays_within_its_bound_and_keeps_the_order():
    n, d, j = 5000, 6, 4
    out = np.array(_play(TransportDelay(d, -1, jitter_steps=j, seed='x'), n))
    started = np.flatnonzero(out >= 0)[0]
    lag = np.arange(n) - out
    assert started >= d and lag[started:].min() >= d and lag[started:].max() <= d + j
    assert np.all(np.diff(out) >= 0)                   # never an older item after a newer one
    assert {int(v) for v in lag[started:]} == set(range(d, d + j + 1))  # every lag occurs
    assert 0 < np.sum(np.diff(out[started:]) == 0) < n  # held steps: jitter gaps


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    def run(seed):
        return _play(TransportDelay(2, -1, jitter_steps=3, drop=0.1, seed=seed), 2000)
    assert run(5) == run(5)
    assert run(5) != run(6)
    a = torque_link(DelayParams(torque=0.003, jitter=0.002, drop=0.05), 0.001, seed=1)
    b = torque_link(DelayParams(torque=0.003, jitter=0.002, drop=0.05), 0.001, seed=1)
    assert [a.step(k, (k, 0.0)) for k in range(500)] == [b.step(k, (k, 0.0)) for k in range(500)]


def test_drops_come_at_their_rate_and_the_drive_holds_the_last_command():
    n, p = 20_000, 0.2
    link = TransportDelay(0, -1, drop=p, seed=3)
    out = _play(link, n)
    assert link.sent == n and abs(link.dropped / n - p) < 0.012  # 4 sigma of a binomial
    # a lost item is never applied: the step holds the previous one (not zero)
    applied = set(out)
    lost = [k for k in range(n) if k not in applied]
    assert len(lost) == link.dropped == link.held_steps
    assert all(out[k] == out[k - 1] for k in lost if k > 0)
    everything_lost = TransportDelay(0, (0.0, 0.0), drop=1.0)
    assert all(everything_lost.step(k, (1.0, 1.0)) == (0.0, 0.0) for k in range(100))


def test_a_resent_step_changes_nothing():
    a = TransportDelay(2, -1, jitter_steps=2, drop=0.2, seed=9)
    b = TransportDelay(2, -1, jitter_steps=2, drop=0.2, seed=9)
    ref = _play(a, 300)
    got = []
    for k in range(300):
        got.append(b.step(k, k))
        if k % 7 == 0:
            assert b.step(k, 'again') == got[-1]  # lockstep's re-sent step: no draw, no item
    assert got == ref


def test_bad_links_are_refused():
    with pytest.raises(ValueError, match='>= 0'):
        TransportDelay(-1, 0)
    with pytest.raises(ValueError, match='probability'):
        TransportDelay(0, 0, drop=1.5)


def test_the_headless_runner_applies_each_command_after_both_delays():
    from ethd_sim.headless import run
    from ethd_sim.scenario import load_scenario
    log = run(load_scenario('fig09_switch', ['duration=0.5', 'delay.torque=0.006',
                                             'delay.sensing=0.002']))
    c = log.ticks
    # joint_states at k carries the effort applied over [k-1, k] (one step), as the drive saw
    # it 2 steps ago (sensing), of a command sent 6 steps before that (torque)
    lag = 1 + 6 + 2
    assert np.array_equal(c['effort1'][lag:], c['cmd_tau1'][:-lag])
    assert np.array_equal(c['effort2'][lag:], c['cmd_tau2'][:-lag])
    assert not c['effort1'][:lag].any()  # zero until the first command is through
