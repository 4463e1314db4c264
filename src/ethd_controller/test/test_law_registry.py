"""Control laws by name: the built-ins are registered, and a third law plugs in from here."""

import math
import subprocess
import sys

import pytest

from ethd_controller import laws
from ethd_controller.control_law import (
    ControlLaw,
    LawInputs,
    LawOutput,
    describe_laws,
    get_law,
    law_names,
    register_law,
    unregister_law,
)
from ethd_controller.controller import (
    MODES,
    STATUS_OK,
    ControlInputs,
    Controller,
    ControllerParams,
)
from ethd_controller.law_smooth import SmoothLaw
from ethd_controller.law_switch import SwitchLaw
from ethd_device.device import WORKSPACE_CENTRE, DeviceParams
from ethd_device.errors import ConfigError
from ethd_device.five_bar import ik

GEOM = DeviceParams().geometry
WALL_X = 0.015


def inputs(finger_x, ring_x):
    """Finger and ring on the workspace's horizontal line, a wall at x = 15 mm."""
    y = WORKSPACE_CENTRE[1]
    return ControlInputs(ik(GEOM, ring_x, y), (0.0, 0.0), (finger_x, y), (0.0, 0.0),
                         WALL_X - finger_x, (1.0, 0.0), WALL_X - ring_x, (1.0, 0.0))


class PureTracking(ControlLaw):
    """PD tracking only: no force display, no Delta X."""

    name = 'tracking_test'
    description = 'PD tracking only, no force display (test law)'

    def compute(self, params: ControllerParams, inp: LawInputs) -> LawOutput:
        return LawOutput(1.0, (0.0, 0.0), (0.0, 0.0),
                         inp.d_finger_center - params.finger_radius,
                         inp.d_ring_center - params.ring_radius)


@pytest.fixture
def tracking_law():
    register_law(PureTracking)
    yield PureTracking
    unregister_law(PureTracking.name)


def test_builtin_laws_registered_in_order():
    assert MODES == ('switch', 'smooth')
    assert law_names()[:2] == ('switch', 'smooth')
    assert get_law('switch') is SwitchLaw and get_law('smooth') is SmoothLaw
    assert 'switch: PD tracking switched off' in describe_laws()


def test_third_law_runs_by_name(tracking_law):
    assert 'tracking_test' in law_names()
    params = ControllerParams(mode='tracking_test').validated()
    c = Controller(params)
    # finger 1.5 mm inside the wall (avatar periphery): the switch law would push back; pure
    # tracking pulls the ring towards the finger and renders no force
    out = c.step(inputs(0.009, 0.0045))
    assert out.status == STATUS_OK and out.mode == 'tracking_test'
    assert out.env_force == (0.0, 0.0) and out.delta_x == (0.0, 0.0)
    assert math.isnan(out.beta) and math.isnan(out.switch_gain)
    assert out.d_finger == pytest.approx(0.015 - 0.009 - 0.0075)
    assert out.tracking_force[0] > 0.5  # ~K_x * 4.5 mm towards the finger
    # a mode change to and from the new law works like the built-ins'
    c.set_params(mode='switch')
    assert c.step(inputs(0.009, 0.0045)).env_force[0] == pytest.approx(-1.5, rel=1e-6)
    c.set_params(mode='tracking_test')
    assert c.step(inputs(0.009, 0.0045)).env_force == (0.0, 0.0)


def test_third_law_matches_unswitched_tracking(tracking_law):
    # with gain 1 and no Delta X the torque is the plain PD of eqs (1), (2), (5)
    inp = inputs(-0.028, -0.03)
    out = Controller(ControllerParams(mode='tracking_test')).step(inp)
    ref = Controller(ControllerParams(mode='switch')).step(inp)  # far from the wall: S = 1
    assert out.torque == ref.torque and out.tracking_force == ref.tracking_force


def test_unregistered_law_is_refused():
    assert 'tracking_test' not in law_names()
    with pytest.raises(ConfigError, match="control_mode: must be one of .*'tracking_test'"):
        ControllerParams(mode='tracking_test').validated()


def test_law_check_hook_refuses_params():
    class Picky(PureTracking):
        name = 'picky_test'

        def check(self, params):
            if params.alpha != 100.0:
                raise ConfigError('alpha: picky_test needs 100')

    register_law(Picky)
    try:
        c = Controller(ControllerParams(mode='picky_test'))
        with pytest.raises(ConfigError, match='picky_test needs'):
            c.set_params(alpha=5.0)
        assert c.params.alpha == 100.0
    finally:
        unregister_law('picky_test')


def test_register_law_refuses_bad_classes():
    class Nameless(ControlLaw):
        pass

    class Clash(PureTracking):
        name = 'switch'

    with pytest.raises(ValueError, match='no name'):
        register_law(Nameless)
    with pytest.raises(ValueError, match='already'):
        register_law(Clash)
    with pytest.raises(ValueError, match='not a ControlLaw'):
        register_law(dict)
    assert get_law('switch') is SwitchLaw


def test_builtin_laws_use_the_equations():
    p = ControllerParams()
    inp = LawInputs((0.0, 0.42), (0.1, 0.0), (0.009, 0.42), (0.05, 0.0), 0.006, (1.0, 0.0),
                    0.015, (1.0, 0.0))
    sw = SwitchLaw().compute(p, inp)
    fe = laws.env_force(p.k_e, p.b_e, 0.006 - p.finger_radius, -0.05, (1.0, 0.0))
    assert sw.env_force == fe and sw.gain == sw.switch_gain == laws.switch_gain(p.alpha, fe)
    sm = SmoothLaw().compute(p, inp)
    assert sm.gain == sm.beta == laws.beta(0.006 - p.finger_radius_max, p.ring_radius,
                                           p.finger_radius_max, p.beta_floor)
    assert sm.delta_x == (0.0, 0.0) and sm.env_force == (0.0, 0.0)  # ring 3 mm clear


def test_law_modules_are_discovered_without_being_imported():
    # controller.py imports no law module: the built-ins come from the package's law_*.py files
    code = ('import sys; from ethd_controller.controller import MODES; print(MODES, '
            "'ethd_controller.law_smooth' in sys.modules)")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "('switch', 'smooth') True"
