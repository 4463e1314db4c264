"""The CiA 402 state machine: the master's path to OPERATION ENABLED on the drive's rules."""

from ethd_drive import cia402 as c


def test_statusword_round_trip():
    for state in (c.SWITCH_ON_DISABLED, c.READY_TO_SWITCH_ON, c.SWITCHED_ON,
                  c.OPERATION_ENABLED, c.QUICK_STOP_ACTIVE, c.FAULT):
        assert c.state_of(c.statusword_of(state)) == state
    assert c.state_of(0x0237) == c.OPERATION_ENABLED and c.state_of(0x0008) == c.FAULT


def test_the_master_reaches_operation_enabled_from_every_state():
    for start in (c.SWITCH_ON_DISABLED, c.READY_TO_SWITCH_ON, c.SWITCHED_ON,
                  c.QUICK_STOP_ACTIVE, c.FAULT):
        state, last, steps = start, 0, 0
        while (cw := c.towards_enabled(state)) is not None:
            edge = bool(cw & 0x80) and not last & 0x80
            state, last, steps = c.next_state(state, cw, edge), cw, steps + 1
            assert steps < 6, start
        assert state == c.OPERATION_ENABLED, start


def test_quick_stop_then_disable_and_fault_needs_an_edge():
    assert c.next_state(c.OPERATION_ENABLED, c.CW_QUICK_STOP) == c.QUICK_STOP_ACTIVE
    assert c.next_state(c.QUICK_STOP_ACTIVE, c.CW_DISABLE_VOLTAGE) == c.SWITCH_ON_DISABLED
    assert c.next_state(c.SWITCHED_ON, c.CW_QUICK_STOP) == c.SWITCH_ON_DISABLED
    assert c.next_state(c.FAULT, c.CW_ENABLE_OPERATION) == c.FAULT
    assert c.next_state(c.FAULT, c.CW_FAULT_RESET, False) == c.FAULT
    assert c.next_state(c.FAULT, c.CW_FAULT_RESET, True) == c.SWITCH_ON_DISABLED
    assert c.next_state(c.SWITCH_ON_DISABLED, c.CW_ENABLE_OPERATION) == c.SWITCH_ON_DISABLED
    assert c.error_text(0x8130) == 'life guard or heartbeat error'
    assert c.error_text(0x2399) == 'current error'
