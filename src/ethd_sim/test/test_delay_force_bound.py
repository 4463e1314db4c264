"""
The force on the finger with a late loop: bounded by the undelayed run's, headless.

The paper's contact experiments of both laws with the torque path late (6 ms, 20 ms; 3 ms with
4 ms of jitter and 5 % of the commands lost) and the joint states late (10 ms): the peak force
of the ring on the finger (the sim's truth) stays within 1.5 x the undelayed run's + 0.5 N,
through the gains scheduled on the measured loop delay or the timing fallback.

Late joint states stamped as sent are the hard case for the switch law (the delay only the
drive's report shows, weighted, :func:`ethd_controller.timing_guard.unseen_delay_weight`):
bounded on fig09 and fig11, not yet on fig10's over-estimated radius or the 2-D corner (the
strict xfails below, which pass once that is fixed).
"""

import math

import numpy as np
import pytest

from ethd_sim.headless import run
from ethd_sim.scenario import load_scenario

DELAYS = {
    'torque 6 ms': ['delay.torque=0.006'],
    'torque 20 ms': ['delay.torque=0.02'],
    'torque 3 ms, jitter 4 ms, 5 % lost': ['delay.torque=0.003', 'delay.jitter=0.004',
                                          'delay.drop=0.05'],
    'joint states 10 ms': ['delay.sensing=0.01'],
    'joint states 3 ms': ['delay.sensing=0.003'],
    'joint states 5 ms': ['delay.sensing=0.005'],
}


def peak_finger_force(scenario, sets):
    t = run(load_scenario(scenario, sets)).ticks
    return float(np.max(np.hypot(t['fc_x'], t['fc_y'])))


@pytest.fixture(scope='module')
def undelayed():
    return {s: peak_finger_force(s, []) for s in
            ('fig09_switch', 'fig12_smooth', 'fig10_switch_over', 'corner_switch')}


#: the switch law's cases that fail today: late joint states stamped as sent
SWITCH_SENSING = pytest.mark.xfail(strict=True, reason=(
    'the switch law with the joint states late (stamped as sent) and the proximity scans on '
    "time: the finger placed in the base frame with a ring pose that old is off by the ring's "
    "speed x the delay, and F_e on the finger's avatar pushes on that error; the weighted "
    'unseen delay schedules fig09 and fig11 stable, not these (70-76 N and 19 N on the '
    'finger)'))
CASES = [pytest.param(s, n) for s in ('fig09_switch', 'fig12_smooth')
         for n in list(DELAYS)[:4]] + [
    pytest.param('fig10_switch_over', 'joint states 3 ms', marks=SWITCH_SENSING),
    pytest.param('corner_switch', 'joint states 5 ms', marks=SWITCH_SENSING)]


@pytest.mark.parametrize('scenario,name', CASES)
def test_a_late_loop_keeps_the_finger_force_bounded(undelayed, scenario, name):
    peak = peak_finger_force(scenario, DELAYS[name])
    bound = 1.5 * undelayed[scenario] + 0.5
    assert math.isfinite(peak) and peak <= bound, \
        f'{scenario}, {name}: {peak:.2f} N on the finger, bound {bound:.2f} N'
