"""
Offline re-run: a bag's recorded scans and joint states through the cores, other parameters.

The recorded raw proximity scans and joint states go through the estimator and controller
cores again, with other parameters, and the result is compared with what was recorded.

The recorded motion is replayed open loop: the re-run shows what the other settings (another
finger radius, the other law, the circle-fit estimator, other gains) *would have commanded* at
the states the device actually went through, not how the closed loop would have evolved
(for that, run the scenario again with ``ethd up --set``). With the recorded settings the re-run
reproduces the recorded torques exactly (the bag holds every input the cores used).

Overrides use the scenario's dotted keys: ``controller.mode=switch``,
``controller.finger_radius=0.003``, ``estimator.method=circle_fit``, ``finger.radius`` is
ignored (it belongs to the simulated operator, not to the controller).
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from ethd_analysis.rundir import is_plain_name
from ethd_bag.bag_read import Recording
from ethd_bag.schema import CONTROLLER_STATE, TickColumns, tick_columns
from ethd_controller.controller import Controller
from ethd_controller.local_world import LocalWorld, control_inputs, world_fields
from ethd_device.device import DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.five_bar import fk_jacobian
from ethd_device.ring_sensors import latency_ticks
from ethd_device.step_inputs import MODEL_DELAY_STEPS
from ethd_estimator.estimator import FingerEstimator, Scan
from ethd_sim.headless import controller_fields, model_for
from ethd_sim.scenario import apply_override, scenario_from_dict

#: What the re-run computes: what the controller publishes per tick (its extrapolated finger
#: estimate and the local model's contacts among it).
RERUN_TOPICS = (CONTROLLER_STATE,)
RERUN_COLUMNS = tick_columns(RERUN_TOPICS)[1:]


def rerun(rec: Recording, overrides: list[str]) -> dict[str, np.ndarray]:
    """
    Feed the recording's scans and joint states through fresh cores with ``overrides``.

    Each scan is fused at its delivery tick (its stamp + the scenario's sensor latency) and
    its local model used from the next tick, as in the headless runner and the graph
    (:mod:`ethd_device.step_inputs`).

    :return: per-tick columns ``t`` and :data:`RERUN_COLUMNS` (the schema's columns of
        ethd/controller_state).
    :raises ConfigError: the bag carries no scenario, or an override is invalid.
    """
    if not rec.scenario:
        raise ConfigError(f'{rec.path}: no scenario in the bag metadata (ethd.scenario); '
                          're-run needs the scene and the parameters it was recorded with')
    data = copy.deepcopy(rec.scenario)
    if isinstance(data, dict) and not (isinstance(data.get('name'), str)
                                       and is_plain_name(data['name'])):
        data['name'] = None  # only the parameters matter here; a stored odd name is dropped
    for o in overrides:
        apply_override(data, o)
    scn = scenario_from_dict(data)
    cols = rec.columns
    for need in ('q1', 'q2', 'dq1', 'dq2'):
        if need not in cols:
            raise ConfigError(f'{rec.path}: no /joint_states: cannot re-run')
    geom = DeviceParams().geometry
    est = FingerEstimator(scn.estimator)
    ctl = Controller(scn.controller, geom)
    scene = scn.scene
    t = cols['t']
    n = len(t)
    out = TickColumns(n, RERUN_TOPICS)
    scan_t = rec.scan_t
    dt = scn.physics.dt
    lag = latency_ticks(scn.sensor_latency, 1.0 / dt) * dt
    world = LocalWorld()
    model_next: tuple[float, object] | None = None
    j = 0
    for k in range(n):
        tk = float(t[k])
        q = (float(cols['q1'][k]), float(cols['q2'][k]))
        dq = (float(cols['dq1'][k]), float(cols['dq2'][k]))
        ring, jac = fk_jacobian(geom, *q)
        ring_vel = (jac[0] * dq[0] + jac[1] * dq[1], jac[2] * dq[0] + jac[3] * dq[1])
        if model_next is not None and model_next[0] <= tk + 1e-9:
            world.model, model_next = model_next[1], None
        while j < len(scan_t) and scan_t[j] + lag <= tk + 1e-9:
            ring_s = ring_at(cols, geom, float(scan_t[j]))
            snap = world.finger = est.update(tk, Scan(rec.scan_counts[j], rec.angles, ring_s,
                                                      float(scan_t[j])))
            model = model_for(scene, snap, scn.controller.finger_radius,
                              scn.controller.ring_radius)[0]
            model_next = (tk + MODEL_DELAY_STEPS * dt, model)
            j += 1
        w = world.at(tk, ring, ring_vel)
        co = ctl.step(control_inputs(q, dq, w, **world.ages()))
        out.add(k, tk, {CONTROLLER_STATE.name: controller_fields(co)
                        | world_fields(w, scn.controller.ring_radius)})
    return out.columns


def ring_at(cols: dict[str, np.ndarray], geom: object, t: float) -> tuple[float, float]:
    """The ring pose of the newest recorded tick at or before ``t`` (s; else the first)."""
    k = max(int(np.searchsorted(cols['t'], t + 1e-9, side='right')) - 1, 0)
    return fk_jacobian(geom, float(cols['q1'][k]), float(cols['q2'][k]))[0]


def compare(rec: Recording, again: dict[str, np.ndarray]) -> dict[str, Any]:
    """RMS and largest differences between the re-run and the recording."""
    cols = rec.columns
    res: dict[str, Any] = {}
    for name, (a, b) in {'torque_nm': (('tau1', 'tau2'), ('tau1', 'tau2')),
                         'env_force_n': (('fe_x', 'fe_y'), ('fe_x', 'fe_y')),
                         'tracking_force_n': (('ft_x', 'ft_y'), ('ft_x', 'ft_y')),
                         'finger_m': (('ctl_f_x', 'ctl_f_y'), ('ctl_f_x', 'ctl_f_y'))
                         }.items():
        d = np.hypot(again[a[0]] - cols[b[0]], again[a[1]] - cols[b[1]])
        d = d[np.isfinite(d)]
        res[f'{name}_rms'] = float(np.sqrt(np.mean(d ** 2))) if len(d) else math.nan
        res[f'{name}_max'] = float(np.max(d)) if len(d) else math.nan
    fe_rec = np.hypot(cols['fe_x'], cols['fe_y'])
    fe_new = np.hypot(again['fe_x'], again['fe_y'])
    res['env_force_peak_recorded_n'] = float(np.nanmax(fe_rec))
    res['env_force_peak_rerun_n'] = float(np.nanmax(fe_new))
    return res
