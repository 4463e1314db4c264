"""
The built-in object dictionary of a CiA 402 servo drive in cyclic synchronous torque mode.

The objects the stack uses, as a :class:`canopen.ObjectDictionary` (a device file's ``eds:
builtin``; a real drive's EDS can be named instead): the communication objects (device type,
error register and field, heartbeat consumer and producer, identity, four RPDOs and TPDOs with
their mappings) and the drive's (controlword, statusword, quick stop option code, modes of
operation and display, position and velocity actual values, target torque, max torque, motor
rated torque, torque actual value, error code). The master and the emulated drives read the
same one.
"""

from __future__ import annotations

from canopen import objectdictionary as od
from canopen.objectdictionary import datatypes as dt

from ethd_drive import cia402 as c

RO, RW, CONST = 'ro', 'rw', 'const'


def _var(name: str, index: int, sub: int, data_type: int, access: str, default: int = 0,
         pdo: bool = False) -> od.ODVariable:
    v = od.ODVariable(name, index, sub)
    v.data_type = data_type
    v.access_type = access
    v.default = default
    v.pdo_mappable = pdo
    return v


def _record(name: str, index: int, members: list[tuple[str, int, str, int]]) -> od.ODRecord:
    rec = od.ODRecord(name, index)
    for sub, (mname, dtype, access, default) in enumerate(members):
        rec.add_member(_var(mname, index, sub, dtype, access, default))
    return rec


def drive_dictionary(node_id: int, rated_torque_mnm: int = 100) -> od.ObjectDictionary:
    """
    The built-in dictionary of the drive at ``node_id``.

    :param rated_torque_mnm: 0x6076's default, mN.m (the emulated drive's motor).
    """
    d = od.ObjectDictionary()
    d.node_id = node_id
    d.bitrate = 1_000_000
    d.add_object(_var('Device type', 0x1000, 0, dt.UNSIGNED32, RO, 0x00020192))
    d.add_object(_var('Error register', c.ERROR_REGISTER, 0, dt.UNSIGNED8, RO, 0, pdo=True))
    field = od.ODArray('Pre-defined error field', c.ERROR_FIELD)
    field.add_member(_var('Number of errors', c.ERROR_FIELD, 0, dt.UNSIGNED8, RW, 0))
    field.add_member(_var('Standard error field', c.ERROR_FIELD, 1, dt.UNSIGNED32, RO, 0))
    d.add_object(field)
    cons = od.ODArray('Consumer heartbeat time', c.CONSUMER_HEARTBEAT)
    cons.add_member(_var('Number of entries', c.CONSUMER_HEARTBEAT, 0, dt.UNSIGNED8, RO, 1))
    cons.add_member(_var('Consumer heartbeat time 1', c.CONSUMER_HEARTBEAT, 1, dt.UNSIGNED32,
                         RW, 0))
    d.add_object(cons)
    d.add_object(_var('Producer heartbeat time', c.PRODUCER_HEARTBEAT, 0, dt.UNSIGNED16, RW,
                      0))
    d.add_object(_record('Identity object', 0x1018, [
        ('Number of entries', dt.UNSIGNED8, RO, 4), ('Vendor-ID', dt.UNSIGNED32, RO, 0),
        ('Product code', dt.UNSIGNED32, RO, 0x402), ('Revision number', dt.UNSIGNED32, RO, 1),
        ('Serial number', dt.UNSIGNED32, RO, node_id)]))
    for n in range(4):
        for com, mapping, base, what in ((0x1400, 0x1600, 0x200, 'RPDO'),
                                         (0x1800, 0x1A00, 0x180, 'TPDO')):
            d.add_object(_record(f'{what} {n + 1} communication parameter', com + n, [
                ('Highest sub-index supported', dt.UNSIGNED8, RO, 5),
                ('COB-ID', dt.UNSIGNED32, RW, (base + 0x100 * n + node_id) | 0x80000000),
                ('Transmission type', dt.UNSIGNED8, RW, 1),
                ('Inhibit time', dt.UNSIGNED16, RW, 0),
                ('Compatibility entry', dt.UNSIGNED8, RW, 0),
                ('Event timer', dt.UNSIGNED16, RW, 0)]))
            d.add_object(_record(f'{what} {n + 1} mapping parameter', mapping + n, [
                ('Number of mapped objects', dt.UNSIGNED8, RW, 0),
                *[(f'Mapped object {i}', dt.UNSIGNED32, RW, 0) for i in range(1, 9)]]))
    d.add_object(_var('Error code', c.ERROR_CODE, 0, dt.UNSIGNED16, RO, 0, pdo=True))
    d.add_object(_var('Controlword', c.CONTROLWORD, 0, dt.UNSIGNED16, RW, 0, pdo=True))
    d.add_object(_var('Statusword', c.STATUSWORD, 0, dt.UNSIGNED16, RO, 0, pdo=True))
    d.add_object(_var('Quick stop option code', c.QUICK_STOP_OPTION, 0, dt.INTEGER16, RW, 2))
    d.add_object(_var('Modes of operation', c.MODES_OF_OPERATION, 0, dt.INTEGER8, RW, 0,
                      pdo=True))
    d.add_object(_var('Modes of operation display', c.MODES_DISPLAY, 0, dt.INTEGER8, RO, 0,
                      pdo=True))
    d.add_object(_var('Position actual value', c.POSITION_ACTUAL, 0, dt.INTEGER32, RO, 0,
                      pdo=True))
    d.add_object(_var('Velocity actual value', c.VELOCITY_ACTUAL, 0, dt.INTEGER32, RO, 0,
                      pdo=True))
    d.add_object(_var('Target torque', c.TARGET_TORQUE, 0, dt.INTEGER16, RW, 0, pdo=True))
    d.add_object(_var('Max torque', c.MAX_TORQUE, 0, dt.UNSIGNED16, RW, 1000, pdo=True))
    d.add_object(_var('Motor rated torque', c.MOTOR_RATED_TORQUE, 0, dt.UNSIGNED32, RW,
                      rated_torque_mnm))
    d.add_object(_var('Torque actual value', c.TORQUE_ACTUAL, 0, dt.INTEGER16, RO, 0,
                      pdo=True))
    return d


def load_dictionary(eds: str, node_id: int, rated_torque_mnm: int = 100
                    ) -> od.ObjectDictionary:
    """The built-in dictionary (``eds == 'builtin'``) or the EDS file's."""
    if eds == 'builtin':
        return drive_dictionary(node_id, rated_torque_mnm)
    from ethd_device.errors import ConfigError
    try:
        return od.import_od(eds, node_id)
    except Exception as exc:  # noqa: BLE001 - canopen raises several types for bad EDS
        raise ConfigError(f'EDS {eds}: {exc}') from None
