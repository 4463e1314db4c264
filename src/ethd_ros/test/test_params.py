"""Parameter specs: every bad value is refused with a reason that names the parameter."""

import math

from ethd_ros.params import Param


def test_nan_and_inf_refused():
    p = Param('alpha', 100.0, '1/N', lo=1e-6, hi=1e6)
    assert 'finite' in p.check(math.nan)
    assert 'finite' in p.check(math.inf)
    assert p.check(50.0) is None


def test_range_checked_per_element():
    p = Param('k_t', [20.0, 15.0], 'N.m/rad', lo=0.0, hi=1000.0, length=2)
    assert p.check([20.0, 15.0]) is None
    assert 'below the minimum' in p.check([20.0, -1.0])
    assert 'above the maximum' in p.check([2000.0, 1.0])
    assert 'expected 2 values' in p.check([1.0])


def test_choices():
    p = Param('control_mode', 'switch', 'law', choices=('switch', 'smooth'))
    assert p.check('smooth') is None
    reason = p.check('fuzzy')
    assert 'control_mode' in reason and 'switch, smooth' in reason


def test_descriptor_carries_range_and_read_only():
    d = Param('rate', 1000.0, 'Hz', lo=1.0, hi=1e5, read_only=True).descriptor()
    assert d.read_only
    assert d.floating_point_range[0].from_value == 1.0
    assert d.floating_point_range[0].to_value == 1e5
    d = Param('seed', 0, 'seed', lo=0, hi=10).descriptor()
    assert d.integer_range[0].to_value == 10


def test_use_sim_time_change_at_run_time_refused():
    import rclpy
    from rclpy.parameter import Parameter

    from ethd_ros.params import NodeParams

    rclpy.init()
    try:
        node = rclpy.create_node('params_use_sim_time_test')
        params = NodeParams(node, [Param('alpha', 100.0, '1/N', lo=1e-6, hi=1e6)])
        (res,) = node.set_parameters([Parameter('use_sim_time', value=True)])
        assert not res.successful and 'use_sim_time' in res.reason
        assert node.get_parameter('use_sim_time').value is False
        (res,) = node.set_parameters([Parameter('use_sim_time', value=False)])  # no change
        assert res.successful
        (res,) = node.set_parameters([Parameter('alpha', value=50.0)])  # others still work
        assert res.successful and params['alpha'] == 50.0
        node.destroy_node()
    finally:
        rclpy.shutdown()
