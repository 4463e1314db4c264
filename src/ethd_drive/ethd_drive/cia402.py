"""
The CiA 402 (IEC 61800-7-201) drive state machine: statusword, controlword, transitions. Pure.

Used by both sides: the master (:mod:`ethd_drive.canopen_backend`) reads a drive's state from
its statusword (0x6041) and asks for the next transition towards OPERATION ENABLED with the
controlword (0x6040); the emulated drive (:mod:`ethd_drive.emulated_drive`) applies a
controlword to its state with :func:`next_state`, as a drive does. The object indices and the
cyclic synchronous torque mode (0x6060 = 10) used by the stack are here too.
"""

from __future__ import annotations

# --- objects (CiA 301 / CiA 402) ------------------------------------------------------------
ERROR_REGISTER = 0x1001
ERROR_FIELD = 0x1003          # pre-defined error field: the newest error code at sub 1
CONSUMER_HEARTBEAT = 0x1016   # sub 1: (node id << 16) | time in ms
PRODUCER_HEARTBEAT = 0x1017   # ms
ERROR_CODE = 0x603F           # the last error code of the drive
CONTROLWORD = 0x6040
STATUSWORD = 0x6041
QUICK_STOP_OPTION = 0x605A
MODES_OF_OPERATION = 0x6060
MODES_DISPLAY = 0x6061
POSITION_ACTUAL = 0x6064
VELOCITY_ACTUAL = 0x606C
TARGET_TORQUE = 0x6071
MAX_TORQUE = 0x6072
MOTOR_RATED_TORQUE = 0x6076   # mN.m
TORQUE_ACTUAL = 0x6077

#: 0x6060: cyclic synchronous torque mode.
MODE_CST = 10

# --- states ---------------------------------------------------------------------------------
NOT_READY = 'NOT READY TO SWITCH ON'
SWITCH_ON_DISABLED = 'SWITCH ON DISABLED'
READY_TO_SWITCH_ON = 'READY TO SWITCH ON'
SWITCHED_ON = 'SWITCHED ON'
OPERATION_ENABLED = 'OPERATION ENABLED'
QUICK_STOP_ACTIVE = 'QUICK STOP ACTIVE'
FAULT_REACTION_ACTIVE = 'FAULT REACTION ACTIVE'
FAULT = 'FAULT'

#: state -> (mask, value) of the statusword (CiA 402, the device control function)
_STATUS: dict[str, tuple[int, int]] = {
    NOT_READY: (0x4F, 0x00),
    SWITCH_ON_DISABLED: (0x4F, 0x40),
    READY_TO_SWITCH_ON: (0x6F, 0x21),
    SWITCHED_ON: (0x6F, 0x23),
    OPERATION_ENABLED: (0x6F, 0x27),
    QUICK_STOP_ACTIVE: (0x6F, 0x07),
    FAULT_REACTION_ACTIVE: (0x4F, 0x0F),
    FAULT: (0x4F, 0x08),
}

# --- controlword commands -------------------------------------------------------------------
CW_SHUTDOWN = 0x0006
CW_SWITCH_ON = 0x0007
CW_ENABLE_OPERATION = 0x000F
CW_DISABLE_VOLTAGE = 0x0000
CW_QUICK_STOP = 0x0002
CW_DISABLE_OPERATION = 0x0007
CW_FAULT_RESET = 0x0080

#: The statusword bits the emulated drive sets besides the state's: voltage enabled (4) in the
#: powered states, remote (9: the controlword is obeyed).
VOLTAGE_ENABLED = 0x0010
REMOTE = 0x0200


def state_of(statusword: int) -> str:
    """The state a statusword shows."""
    for state, (mask, value) in _STATUS.items():
        if statusword & mask == value:
            return state
    return NOT_READY


def statusword_of(state: str) -> int:
    """The statusword of ``state`` (with voltage enabled where powered, and remote)."""
    word = _STATUS[state][1] | REMOTE
    if state in (READY_TO_SWITCH_ON, SWITCHED_ON, OPERATION_ENABLED, QUICK_STOP_ACTIVE):
        word |= VOLTAGE_ENABLED
    if state in (READY_TO_SWITCH_ON, SWITCHED_ON, OPERATION_ENABLED):
        word |= 0x0020  # quick stop bit high: not active
    return word


def command_of(controlword: int) -> str:
    """The command a controlword holds (CiA 402's bit patterns), or '' for none."""
    cw = controlword
    if cw & 0x80:
        return 'fault reset'
    if cw & 0x02 == 0:
        return 'disable voltage'
    if cw & 0x06 == 0x02:
        return 'quick stop'
    if cw & 0x0F == 0x06 or cw & 0x0F == 0x0E:
        return 'shutdown'
    if cw & 0x0F == 0x07:
        return 'switch on'  # also 'disable operation' from OPERATION ENABLED
    if cw & 0x0F == 0x0F:
        return 'enable operation'
    return ''


def next_state(state: str, controlword: int, fault_reset_edge: bool = False) -> str:
    """
    The state a drive in ``state`` goes to on ``controlword`` (transitions 2-16 of CiA 402).

    :param fault_reset_edge: bit 7 rose with this controlword (a fault reset is its edge).
    """
    cmd = command_of(controlword)
    if state in (FAULT, FAULT_REACTION_ACTIVE):
        return SWITCH_ON_DISABLED if state == FAULT and cmd == 'fault reset' and \
            fault_reset_edge else state
    if cmd in ('disable voltage', 'fault reset'):
        return SWITCH_ON_DISABLED if state != NOT_READY else state
    if cmd == 'quick stop':
        if state == OPERATION_ENABLED:
            return QUICK_STOP_ACTIVE
        return SWITCH_ON_DISABLED if state in (READY_TO_SWITCH_ON, SWITCHED_ON) else state
    if state == QUICK_STOP_ACTIVE:
        return OPERATION_ENABLED if cmd == 'enable operation' else state
    if cmd == 'shutdown':
        return READY_TO_SWITCH_ON if state in (SWITCH_ON_DISABLED, SWITCHED_ON,
                                               OPERATION_ENABLED) else state
    if cmd == 'switch on':
        return SWITCHED_ON if state in (READY_TO_SWITCH_ON, OPERATION_ENABLED) else state
    if cmd == 'enable operation':
        if state == SWITCHED_ON:
            return OPERATION_ENABLED
        if state == READY_TO_SWITCH_ON:  # switch on and enable at once (transitions 3 + 4)
            return OPERATION_ENABLED
    return state


def towards_enabled(state: str) -> int | None:
    """
    The controlword of the next transition towards OPERATION ENABLED; None once there.

    FAULT: fault reset (the caller sends 0 first so that bit 7 rises); QUICK STOP ACTIVE:
    disable voltage (start again from SWITCH ON DISABLED).
    """
    return {
        FAULT: CW_FAULT_RESET,
        FAULT_REACTION_ACTIVE: None,
        QUICK_STOP_ACTIVE: CW_DISABLE_VOLTAGE,
        NOT_READY: None,
        SWITCH_ON_DISABLED: CW_SHUTDOWN,
        READY_TO_SWITCH_ON: CW_SWITCH_ON,
        SWITCHED_ON: CW_ENABLE_OPERATION,
        OPERATION_ENABLED: None,
    }[state]


#: CiA 301 error codes the emulated drives raise and the master names in its log.
ERROR_TEXT = {
    0x0000: 'no error',
    0x2310: 'continuous over-current',
    0x3210: 'DC link over-voltage',
    0x4310: 'drive over-temperature',
    0x5530: 'EEPROM fault',
    0x7305: 'incremental sensor 1 fault',
    0x8130: 'life guard or heartbeat error',
    0x8611: 'following error',
    0x8700: 'SYNC controller: SYNC lost',
    0xFF00: 'manufacturer specific',
}


def error_text(code: int) -> str:
    """A CiA 301 / 402 error code in words (its class when not listed)."""
    if code in ERROR_TEXT:
        return ERROR_TEXT[code]
    classes = {0x1: 'generic', 0x2: 'current', 0x3: 'voltage', 0x4: 'temperature',
               0x5: 'device hardware', 0x6: 'device software', 0x7: 'additional modules',
               0x8: 'monitoring', 0x9: 'external', 0xF: 'additional functions'}
    return f'{classes.get(code >> 12, "unknown")} error'
