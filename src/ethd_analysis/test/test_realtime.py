"""Real-time figures from synthetic timing columns with known periods, gaps and latencies."""

import numpy as np
import pytest

from ethd_analysis.realtime import analyse_timing

MS = 1_000_000  # ns


def _run(n=1000, jitter_at=500, latency=700_000, stale_at=(10, 11)):
    st = np.arange(n, dtype=np.int64) * MS
    st[jitter_at:] += 3 * MS                        # one period 3 ms late
    js_rx = st + 100_000                            # the recorder got each step 0.1 ms later
    tau_rx = st + latency + 100_000                 # and its torque ``latency`` after the step
    status = np.zeros(n, dtype=np.int64)
    status[list(stale_at)] = 1
    scans = st[::3]                                 # a scan every third step, fused at once
    age = np.zeros(n)
    age[1::3], age[2::3] = 1e-3, 2e-3
    return {
        'joint_states': {'stamp': st, 'rx': js_rx, 'seq': np.zeros(0), 'status': np.zeros(0),
                         'age': np.zeros(0)},
        'ethd/joint_torques': {'stamp': st, 'rx': tau_rx, 'seq': np.zeros(0),
                               'status': np.zeros(0), 'age': np.zeros(0)},
        'ethd/controller_state': {'stamp': st, 'rx': tau_rx, 'seq': np.arange(n),
                                  'status': status, 'age': np.zeros(0)},
        'ethd/finger': {'stamp': st, 'rx': tau_rx, 'seq': np.delete(np.arange(n), 7),
                        'status': np.zeros(0), 'age': age},
        'ethd/proximity': {'stamp': scans, 'rx': scans, 'seq': np.arange(len(scans)),
                           'status': np.zeros(0), 'age': np.zeros(0)},
    }


def test_rates_periods_fresh_ticks_latencies_and_gaps():
    r = analyse_timing(_run())
    assert r['ticks'] == 1000
    assert r['controller_rate_hz'] == pytest.approx(999 / 1.002, rel=1e-6)
    assert r['period_error_ms']['p50'] == pytest.approx(0.0, abs=1e-9)
    assert r['period_error_ms']['max'] == pytest.approx(3.0)
    assert r['fresh_ticks_percent'] == pytest.approx(99.8)
    # against the stamp: the recorder's 0.1 ms reception lag is included
    assert r['chain_latency_ms']['p50'] == pytest.approx(0.8)
    # reception against reception: the lag cancels
    assert r['sensor_to_torque_latency_ms']['p50'] == pytest.approx(0.7)
    assert r['sensor_to_torque_latency_ms']['n'] == 334
    assert r['per_topic']['ethd/finger']['seq_gaps'] == 1
    assert r['per_topic']['ethd/controller_state']['seq_gaps'] == 0


def test_fresh_ticks_counted_inside_the_window_only():
    r = analyse_timing(_run(stale_at=(900, 901)), window=(0.0, 0.5))
    assert r['fresh_ticks_percent'] == 100.0


def test_too_few_ticks_is_reported_not_raised():
    assert 'error' in analyse_timing({})
