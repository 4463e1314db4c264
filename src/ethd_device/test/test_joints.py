"""Joint arrays read by name."""

import math

from ethd_device.joints import by_name


def test_the_devices_names_in_order():
    j = by_name(['joint1', 'joint2'], [1.0, 2.0], [3.0, 4.0])
    assert j.position == (1.0, 2.0) and j.velocity == (3.0, 4.0) and j.reason == ''
    assert all(math.isnan(v) for v in j.effort)   # an empty array: no values


def test_swapped_names_are_read_by_name():
    j = by_name(['joint2', 'joint1'], [2.0, 1.0], [4.0, 3.0], [6.0, 5.0])
    assert j.position == (1.0, 2.0) and j.velocity == (3.0, 4.0) and j.effort == (5.0, 6.0)


def test_unknown_missing_repeated_names_are_refused_with_the_reason():
    for names, why in ((['a', 'b'], 'unknown a, b; missing joint1, joint2'),
                       (['joint1'], 'missing joint2'),
                       (['joint1', 'joint1', 'joint2'], 'repeated joint1'),
                       (['joint1', 'joint2', 'joint3'], 'unknown joint3')):
        j = by_name(names, [0.0] * len(names))
        assert why in j.reason and all(math.isnan(v) for v in j.position), names


def test_arrays_of_another_length_are_refused():
    j = by_name(['joint1', 'joint2'], [1.0, 2.0], [3.0])
    assert j.reason == '1 velocity values for 2 joint names'
