"""
How well a real-time run kept the 1 kHz loop, measured from its bag (pure: no rclpy).

The bag must be recorded with receive-time stamps (``ethd bag record --stamps receive``, the
default of ``ethd up --realtime``): a message's bag time is when the recorder's DDS reader got
it, its header stamp is when its data was sampled (the sim's step for the control chain, the
scan for the ring driver). From these:

- ``controller_rate_hz``: controller ticks per second of stamps over the run;
- ``period_error_ms``: |stamp period - 1 ms| (p50, p99, max), and the same of the receive times
  (``receive_period_error_ms``: the jitter a motor driver would see);
- ``fresh_ticks_percent``: ticks with status OK among the ticks while the scenario ran;
- ``sensor_to_torque_latency_ms``: from the scan to the first torque received after the
  finger state that fused it (p50, p99, max), both as the recorder received them (the scan's
  time as the reception of its step's joint state): the recorder's own lag cancels out;
- ``chain_latency_ms``: from a step's joint-state stamp to the reception of its torque;
- per topic: messages received, achieved rate, ``seq`` gaps (messages the recorder missed).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

#: Nominal rates (Hz) of the streams the real-time loop is judged on (relative names).
NOMINAL = {'ethd/proximity': 300.0, 'ethd/finger': 300.0, 'ethd/contact': 300.0,
           'ethd/controller_state': 1000.0, 'ethd/joint_torques': 1000.0,
           'joint_states': 1000.0, 'ethd/finger_truth': 1000.0}
PERIOD = 1e-3


def _pct(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) if len(x) else math.nan


def _spread(x: np.ndarray, scale: float = 1e3) -> dict[str, float]:
    return {'p50': _pct(x, 50) * scale, 'p99': _pct(x, 99) * scale,
            'max': float(np.max(x)) * scale if len(x) else math.nan}


def _ns(stamp: Any) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def read_timing(bag: str | Path, namespace: str = '') -> dict[str, dict[str, np.ndarray]]:
    """
    The timing columns of a real-time bag.

    :return: per topic (relative name): ``rx`` (bag time, ns), ``stamp`` (header, ns), and
        ``seq``, ``status``, ``age`` (s) where the type has them.
    """
    from rosbags.highlevel import AnyReader

    from ethd_bag.typestore import typestore
    prefix = namespace.rstrip('/') + '/'
    out: dict[str, dict[str, list]] = {}
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic.startswith(prefix)
                 and c.topic[len(prefix):] in NOMINAL]
        for conn, rx, raw in reader.messages(conns):
            topic = conn.topic[len(prefix):]
            try:
                m = reader.deserialize(raw, conn.msgtype)
            except Exception:  # noqa: BLE001 - a foreign or corrupt message: not counted
                continue
            d = out.setdefault(topic, {'rx': [], 'stamp': [], 'seq': [], 'status': [],
                                       'age': []})
            d['rx'].append(rx)
            d['stamp'].append(_ns(m.header.stamp))
            if hasattr(m, 'seq'):
                d['seq'].append(m.seq)
            if topic == 'ethd/controller_state':
                d['status'].append(m.status)
            if topic == 'ethd/finger':
                d['age'].append(m.measurement_age if m.valid else math.inf)
    return {t: {k: np.asarray(v) for k, v in d.items()} for t, d in out.items()}


def _first_at_or_after(sorted_keys: np.ndarray, values: np.ndarray, keys: np.ndarray
                       ) -> np.ndarray:
    i = np.searchsorted(sorted_keys, keys)
    ok = i < len(sorted_keys)
    res = np.full(len(keys), np.nan)
    res[ok] = values[i[ok]]
    return res


def analyse_timing(data: dict[str, dict[str, np.ndarray]],
                   window: tuple[float, float] | None = None) -> dict[str, Any]:
    """
    The real-time figures of one run (see the module docstring).

    :param window: (start, end) in s of the scenario, relative to the first controller tick;
        ``fresh_ticks_percent`` counts the ticks inside it (default: all).
    """
    out: dict[str, Any] = {}
    ctl = data.get('ethd/controller_state')
    if ctl is None or len(ctl['stamp']) < 3:
        return {'error': 'fewer than 3 controller ticks recorded'}
    order = np.argsort(ctl['stamp'], kind='stable')
    st, rx, status = ctl['stamp'][order], ctl['rx'][order], ctl['status'][order]
    span = (st[-1] - st[0]) * 1e-9
    out['ticks'] = int(len(st))
    out['duration_s'] = span
    out['controller_rate_hz'] = (len(st) - 1) / span if span > 0 else math.nan
    out['period_error_ms'] = _spread(np.abs(np.diff(st) * 1e-9 - PERIOD))
    out['receive_period_error_ms'] = _spread(np.abs(np.diff(np.sort(rx)) * 1e-9 - PERIOD))
    t = (st - st[0]) * 1e-9
    inside = np.ones(len(t), bool) if window is None else (t >= window[0]) & (t <= window[1])
    n_in = int(inside.sum())
    out['fresh_ticks_percent'] = 100.0 * float(np.sum(status[inside] == 0)) / n_in \
        if n_in else math.nan
    # torque receptions by stamp (the step they were computed for)
    tau = data.get('ethd/joint_torques')
    if tau is not None and len(tau['stamp']):
        o = np.argsort(tau['stamp'], kind='stable')
        tau_st, tau_rx = tau['stamp'][o], tau['rx'][o].astype(float)
        js = data.get('joint_states')
        if js is not None and len(js['stamp']):
            got = _first_at_or_after(tau_st, tau_rx, js['stamp'])
            exact = _first_at_or_after(tau_st, tau_st.astype(float), js['stamp'])
            lat = (got - js['stamp'])[exact == js['stamp']] * 1e-9
            out['chain_latency_ms'] = _spread(lat)
        fin = data.get('ethd/finger')
        if fin is not None and len(fin['stamp']):
            age = fin['age']
            ok = np.isfinite(age)
            scan_t = np.round(fin['stamp'][ok] - age[ok] * 1e9).astype(np.int64)
            f_rx = fin['rx'][ok].astype(float)
            # one state per scan: the earliest received per scan time
            first: dict[int, float] = {}
            for sc, r in zip(scan_t.tolist(), f_rx.tolist()):
                key = int(round(sc / 1e4))  # 10 us bins absorb float rounding of the age
                if key not in first or r < first[key]:
                    first[key] = r
            pairs = sorted((r, key * 10_000) for key, r in first.items())
            f_first = np.array([r for r, _ in pairs], dtype=float)
            scans = np.array([sc for _, sc in pairs], dtype=np.int64)
            rx_sorted = np.sort(tau_rx)
            idx = np.searchsorted(rx_sorted, f_first, side='left')
            got = np.where(idx < len(rx_sorted),
                           rx_sorted[np.minimum(idx, len(rx_sorted) - 1)], np.nan)
            exact = np.ones(len(got), bool)
            # the scan's sample time as the recorder saw it: the reception of the joint state
            # of the scan's step (same stamp); the recorder's own lag cancels in the difference
            js = data.get('joint_states')
            if js is not None and len(js['stamp']):
                jo = np.argsort(js['stamp'], kind='stable')
                js_st, js_rx = js['stamp'][jo], js['rx'][jo].astype(float)
                near = _first_at_or_after(js_st, js_st.astype(float), scans)
                seen = _first_at_or_after(js_st, js_rx, scans)
                ok = exact & (np.abs(near - scans) < 20_000)   # the scan's step was recorded
                lat = (got - seen)[ok] * 1e-9
                # a torque received before its scan's step: a pairing broken by lost messages
                lat = lat[np.isfinite(lat) & (lat >= 0)]
                out['sensor_to_torque_latency_ms'] = {**_spread(lat), 'n': int(len(lat))}
    per_topic = {}
    rx_all = np.concatenate([d['rx'] for d in data.values() if len(d['rx'])])
    rx_span = (rx_all.max() - rx_all.min()) * 1e-9 if len(rx_all) else math.nan
    for topic, rate in NOMINAL.items():
        d = data.get(topic)
        n = 0 if d is None else len(d['rx'])
        seq = np.sort(d['seq']) if d is not None and len(d['seq']) else np.zeros(0)
        gaps = int(np.sum(np.clip(np.diff(seq) - 1, 0, None))) if len(seq) > 1 else 0
        s = d['stamp'] if d is not None else np.zeros(0)
        stamp_span = (s.max() - s.min()) * 1e-9 if len(s) > 1 else math.nan
        per_topic[topic] = {'received': n, 'seq_gaps': gaps, 'nominal_hz': rate,
                            'achieved_hz': (n - 1) / stamp_span if n > 1 else math.nan}
    out['per_topic'] = per_topic
    out['receive_span_s'] = rx_span
    return out
