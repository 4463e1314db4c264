"""The lockstep tick gate: complete ticks in stamp order, timeouts, re-sent and late inputs."""

import pytest

from ethd_ros.tick_gate import TickGate


def test_tick_released_only_when_every_input_is_in():
    g = TickGate(timeout=0.5)
    assert g.open(1000, {'finger', 'contact'}, now=0.0) == 'new'
    g.put('joints', 1000, 'q')
    g.put('finger', 1000, 'f')
    assert g.pop(0.01) == []
    g.put('contact', 1000, 'c')
    (tick,) = g.pop(0.02)
    assert tick.stamp == 1000 and tick.missing == ()
    assert tick.inputs == {'joints': 'q', 'finger': 'f', 'contact': 'c'}


def test_inputs_may_arrive_before_the_tick_opens_and_order_is_kept():
    g = TickGate(timeout=0.5)
    g.put('finger', 2000, 'f2')      # early input of a later tick
    g.open(1000, {'finger'}, 0.0)
    g.open(2000, {'finger'}, 0.0)
    assert g.pop(0.0) == []          # tick 1000 blocks tick 2000
    g.put('finger', 1000, 'f1')
    assert [t.stamp for t in g.pop(0.0)] == [1000, 2000]


def test_missing_input_times_out_and_is_named():
    g = TickGate(timeout=0.5)
    g.open(1000, {'finger'}, now=10.0)
    assert g.pop(10.4) == []
    (tick,) = g.pop(10.6)
    assert tick.missing == ('finger',)
    assert g.timed_out == 1


def test_resent_tick_is_a_duplicate_and_late_inputs_are_dropped():
    g = TickGate(timeout=0.5)
    g.open(1000, set(), 0.0)
    assert len(g.pop(0.0)) == 1
    assert g.open(1000, set(), 0.1) == 'duplicate'
    assert g.put('finger', 1000, 'late') is False
    assert g.late == 1
    assert g.pop(1.0) == []


def test_timeout_must_be_positive():
    with pytest.raises(ValueError):
        TickGate(timeout=0.0)


def test_realtime_gate_drops_a_waiting_tick_once_a_later_one_is_complete():
    g = TickGate(timeout=0.5, supersede=True)
    g.open(1000, {'finger'}, 0.0)
    g.open(2000, {'finger'}, 0.0)
    g.put('finger', 2000, 'f2')     # finger of tick 1000 never comes
    (tick,) = g.pop(0.0)
    assert tick.stamp == 2000 and tick.missing == ()
    assert g.skipped == 1 and g.timed_out == 0
    assert g.put('finger', 1000, 'late') is False  # older than what was released


def test_lockstep_gate_never_supersedes():
    g = TickGate(timeout=0.5)
    g.open(1000, {'finger'}, 0.0)
    g.open(2000, {'finger'}, 0.0)
    g.put('finger', 2000, 'f2')
    assert g.pop(0.1) == [] and g.waiting == 2
    (t1, t2) = g.pop(0.6)
    assert (t1.stamp, t1.missing, t2.stamp, t2.missing) == (1000, ('finger',), 2000, ())


def test_latency_stats_quantiles_and_windows():
    from ethd_ros.latency import BIN, LatencyStats
    s = LatencyStats()
    for i in range(100):
        s.add(0.001 if i < 99 else 0.010)   # 99 x 1 ms, one 10 ms outlier
    s.add(-1.0)                              # a foreign clock: ignored
    s.add(float('nan'))
    w = s.window()
    assert w['n'] == 100 and w['max_ms'] == pytest.approx(10.0)
    assert 1.0 <= w['p50_ms'] <= 1.0 + BIN * 1e3 + 1e-9
    assert 1.0 <= w['p99_ms'] <= 1.0 + BIN * 1e3 + 1e-9
    assert s.window()['n'] == 0 and s.overall()['n'] == 100
    s.add(5.0)                               # beyond the last bin: counted there
    assert s.overall()['max_ms'] == pytest.approx(5000.0)


def test_arrival_times_travel_with_the_tick():
    from ethd_ros.ticks import arrival_ages

    g = TickGate(timeout=0.5)
    g.open(1000, {'finger'}, now=10.0)
    g.put('joints', 1000, 'q', now=10.0)
    g.put('finger', 1000, 'f', now=10.25)
    (tick,) = g.pop(10.3)
    assert tick.arrived == {'joints': 10.0, 'finger': 10.25}
    assert arrival_ages(tick, now=11.0) == pytest.approx({'joints': 1.0, 'finger': 0.75})
