"""
Hardware profiles: named bundles of scenario keys (pure data).

A scenario selects one with its ``profile`` key (``ethd experiment --profile NAME`` and
``ethd up --profile NAME`` set it, like ``--set profile=NAME``). The profile's keys go *under*
the scenario's own: precedence is profile < scenario file < ``--set`` overrides. Every key is
an ordinary dotted scenario key with the ranges of :data:`ethd_sim.scenario.RANGES`.

- ``default``: this project's design (empty bundle: the dataclass defaults). The tracking
  error is taken in the base frame, X_f/0 (Kalman, extrapolated) - X_r/0 (encoders, 1 kHz), so
  the ring's own motion is fed back without sensing delay; the circle-fit estimator; no
  modelled transport delay of the scans.
- ``paper``: the hardware of Gonzalez, Bachta & Gosselin (ICRA 2015, Sec. III-A) as the paper
  states or implies it. See :data:`PAPER_WHY` for the reason of each key.
"""

from __future__ import annotations

import copy
from typing import Any

#: profile name -> {dotted scenario key: value}
PROFILES: dict[str, dict[str, Any]] = {
    'default': {},
    'paper': {
        'estimator.method': 'polygon',
        'estimator.frame': 'ring',
        'controller.tracking_frame': 'relative',
        'sensors.noise_scale': 5.0,
        'sensors.latency': 0.0,
        'controller.derivative': 'difference',
        'controller.derivative_filter_hz': 50.0,
    },
}

#: why each key of the ``paper`` profile has its value (the README's table is built from it)
PAPER_WHY: dict[str, str] = {
    'estimator.method': 'stated: "an estimate of the finger\'s location is computed as the '
                        'center of the polygon obtained from the measurements"',
    'estimator.frame': 'stated: the tracking error is "directly obtained by measuring X_r/f" '
                       '(300 Hz) and "a Kalman filter dedicated to extrapolating the finger\'s '
                       'position" bridges 300 Hz to 1 kHz: the filter runs on the sensors\' '
                       'own measurement, the finger relative to the ring',
    'controller.tracking_frame': 'stated: eq (5), eps_X = -X_r/f - Delta X with X_r/f from the '
                                 'ring sensors (extrapolated), not from the encoders',
    'sensors.noise_scale': 'stated: centre precision +-0.3 mm; five times the count noise '
                           'of the default sensor model puts the 95th percentile of the '
                           'polygon centre error at 0.29 mm with the finger clear of the ring '
                           '(the default model: 0.06 mm; test_profiles)',
    'sensors.latency': 'implied: the paper\'s tracking gains are "the maximum values '
                       'guaranteeing the robot stability in free space, allowing for a finger '
                       'tracking at speeds up to 0.45 m/s". With eq (5) in the relative frame, '
                       "its derivative differenced (below) and no transport delay (the 300 Hz "
                       "sampling's own 0-3.3 ms only) the paper's gains track a finger moving "
                       'to and fro at 0.15-0.45 m/s without touching it (F_t 1.4-1.6 N, the '
                       'paper: "up to 1.5 N") and 1.5x them do not: they are at the stability '
                       'limit, as stated. One tick (1 ms) of delay tracks with F_t at 1.7-1.8 N, '
                       'two ticks collide (54-60 N), so none is modelled; the key stays for '
                       'exploring (test_profiles)',
    'controller.derivative': 'stated: eq (2), tau_t = (K_t + B_t s) eps_theta, and eq (6), '
                             'F_e = (K_e + B_e s) d_f n: the derivative of the measured '
                             'error and distance, taken here as their difference from one '
                             '1 kHz tick to the next (the default profile takes the Kalman '
                             "filter's velocity instead); the paper ascribes F_t's free-space "
                             'oscillation to "limitations on the tracking system frequency", '
                             'which the difference of a 300 Hz measurement shows and the '
                             "filter's velocity does not",
    'controller.derivative_filter_hz': 'assumed: a first-order low-pass on those differences '
                                       "(the usual practical form of a PD's s; the paper "
                                       'gives none). 50 Hz puts the free-space F_t at the '
                                       'stated "up to 1.5 N": 1.4-1.6 N tracking a finger '
                                       'to and fro at 0.15-0.45 m/s, 1.2-1.6 N in fig09 over '
                                       'ten seeds (calibrated on that statement, as '
                                       'noise_scale is on the +-0.3 mm); unfiltered: 3.5-6.8 N',
}


def profile_names() -> tuple[str, ...]:
    """The profiles, ``default`` first."""
    return tuple(PROFILES)


def profile_data(name: str) -> dict[str, Any]:
    """
    The nested scenario data of profile ``name`` (a fresh copy).

    :raises KeyError: unknown profile.
    """
    out: dict[str, Any] = {}
    for key, value in PROFILES[name].items():
        node = out
        *parents, leaf = key.split('.')
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = copy.deepcopy(value)
    return out


def merge_under(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    """
    ``top`` over ``base``, section by section (a new dict; neither argument changes).

    A mapping in both is merged key by key; any other value of ``top`` replaces ``base``'s.
    """
    out = copy.deepcopy(base)
    for key, value in top.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge_under(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out
