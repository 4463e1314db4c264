"""
Cost of one scan in the estimator, per centre method, measured side by side.

The scans are the sim's sensor model (:class:`ethd_device.ring_sensors.RingSensors`, noise on)
of a 7.5 mm finger moving on a path (as scans come, 300 a second): ``clear``, round the ring
centre at 0 to 3.5 mm, never nearer the ring than 1 mm; ``contact``, round the ring against
it, touching to pressed 2 mm. Every estimator first sees 60 scans of the finger at the ring
centre (the sensor-model fit learns its radius there, as in use, which turns its contact
prior and its second start on). Each method runs them in turn, round after round, so that a
loaded machine slows every method alike. The figure of a method is the median
over rounds of its mean time per scan; the ratio is to the baseline, the circle fit through the
contour points (the default until the sensor-model fit).
"""

from __future__ import annotations

import math
import statistics
import time
from typing import Any

import numpy as np

from ethd_device.ring_sensors import RingSensors
from ethd_estimator.disc_fit import DiscFitSettings
from ethd_estimator.estimator import EstimatorConfig, FingerEstimator

SCAN_KINDS = ('clear', 'contact')
#: name -> estimator settings; the first is the baseline
METHODS: dict[str, dict[str, Any]] = {
    'circle_fit points (baseline)': {'method': 'circle_fit', 'circle_model': 'points'},
    'circle_fit sensors': {'method': 'circle_fit', 'circle_model': 'sensors'},
    'circle_fit sensors, no 2nd start': {'method': 'circle_fit', 'circle_model': 'sensors',
                                         'disc': DiscFitSettings(contact_probe=0.0)},
    'polygon': {'method': 'polygon'},
}
LEARN_SCANS = 60


def bench_scans(count: int = 200, kind: str = 'clear', seed: int = 0) -> list[np.ndarray]:
    """
    Counts of ``count`` scans of the finger on its path.

    :param kind: ``clear`` or ``contact`` (see the module docstring).
    """
    if kind not in SCAN_KINDS:
        raise ValueError(f'kind must be one of {SCAN_KINDS}')
    rs, rng = RingSensors(), np.random.default_rng(seed)
    radius = 0.0075
    out = []
    for k in range(count):
        u = k / count
        a = 2.0 * math.pi * 2.0 * u                  # two turns
        if kind == 'clear':
            c = 0.00175 * (1.0 - math.cos(2.0 * math.pi * 3.0 * u))
        else:
            c = rs.ring_radius - radius + 0.001 * (1.0 - math.cos(2.0 * math.pi * 3.0 * u))
        out.append(rs.read((c * math.cos(a), c * math.sin(a)), radius, rng))
    return out


def bench_estimator(rounds: int = 15, scans: int = 200, what: str = 'centre',
                    kind: str = 'clear') -> dict[str, tuple[float, float]]:
    """
    Microseconds per scan of each method and its ratio to the baseline.

    :param what: ``centre`` (counts -> centre) or ``add_scan`` (also the Kalman update).
    :param kind: the scans, :func:`bench_scans`.
    :return: name -> (us per scan, ratio to the first method).
    """
    data = bench_scans(scans, kind)
    angles = RingSensors().angles
    ests = {name: FingerEstimator(EstimatorConfig(**kw)) for name, kw in METHODS.items()}
    rs, rng = RingSensors(), np.random.default_rng(1)
    learn = [rs.read((0.0, 0.0), 0.0075, rng) for _ in range(LEARN_SCANS)]
    for est in ests.values():
        for c in learn:
            est.centre(c, angles)
    times: dict[str, list[float]] = {name: [] for name in METHODS}
    for _ in range(rounds):
        for name, est in ests.items():
            if what == 'centre':
                t0 = time.perf_counter()
                for c in data:
                    est.centre(c, angles)
            else:
                t0 = time.perf_counter()
                for k, c in enumerate(data):
                    est.add_scan(c, angles, (0.0, 0.42), k * 1e-3)
            times[name].append((time.perf_counter() - t0) / len(data) * 1e6)
    med = {name: statistics.median(v) for name, v in times.items()}
    base = next(iter(med.values()))
    return {name: (us, us / base) for name, us in med.items()}


def main() -> None:
    """Print the tables: counts -> centre, and the whole scan (with the Kalman update)."""
    for what in ('centre', 'add_scan'):
        for kind in SCAN_KINDS:
            print(f'\n{what}, finger {kind}: us per scan (median of rounds), ratio to the '
                  'baseline')
            for name, (us, ratio) in bench_estimator(what=what, kind=kind).items():
                print(f'  {name:30s} {us:8.1f} us  x{ratio:.2f}')


if __name__ == '__main__':
    main()
