"""
The node table of the graph: which executables a graph run starts, by (package, executable).

The node of each executable has the package's name (``/ethd_ring_driver``, ...), the recorder
is ``/ethd_recorder``.
"""

from __future__ import annotations

#: The four processing nodes, started before the sim.
GRAPH = (('ethd_ring_driver', 'ring_driver'), ('ethd_estimator', 'estimator'),
         ('ethd_virtual_env', 'virtual_env'), ('ethd_controller', 'controller'))
#: The sim, started last (it waits for the others before step 0).
SIM = ('ethd_sim', 'sim')
#: ``--drive canopen``: the drive node in the sim's place for the motors, and the emulated
#: CiA 402 drives (with the device's physics) in its place for the world, started last.
DRIVE = ('ethd_drive', 'drive')
EMULATOR = ('ethd_drive', 'emulated_drives')
DRIVE_NODE, EMULATOR_NODE = 'ethd_drive', 'ethd_drive_emulator'
#: The paths to the motors: the sim's topics (default) or CiA 402 drives over CANopen.
DRIVES = ('topics', 'canopen')
#: The recorder (an ethd_tools executable, started by name).
RECORDER = ('ethd_tools', 'record')
RECORDER_NODE = 'ethd_recorder'
#: The composed control side: ring driver, estimator, virtual env and controller in one
#: process (``ethd_bringup composed``), the sim and the recorder in their own.
COMPOSED = ('ethd_bringup', 'composed')
#: How the four processing nodes are deployed: one process each, or composed in one.
DEPLOYMENTS = ('auto', 'separate', 'composed')
#: ``auto`` composes below this many cores: five node processes and a recorder each want one.
SEPARATE_MIN_CORES = 6


def resolve_deployment(deployment: str, cores: int | None = None) -> str:
    """
    'separate' or 'composed' for ``deployment`` ('auto': by the core count).

    :raises ValueError: an unknown deployment.
    """
    if deployment not in DEPLOYMENTS:
        raise ValueError(f"deployment must be one of {', '.join(DEPLOYMENTS)}, got "
                         f"'{deployment}'")
    if deployment != 'auto':
        return deployment
    import os
    return 'separate' if (cores or os.cpu_count() or 1) >= SEPARATE_MIN_CORES else 'composed'


def joint_state_subscribers(deployment: str, record: bool, own: tuple[str, ...] = ()) -> int:
    """
    DDS subscribers of joint_states the sim waits for before step 0.

    :param own: composed: executables of :data:`GRAPH` that still run in their own process.
    """
    readers = {'estimator', 'controller'}  # the nodes that read it (the controller ticks on it)
    if deployment != 'composed':
        return len(readers) + (1 if record else 0)
    # composed: the composed readers share one subscription (the in-process bus)
    alone = readers & set(own)
    return (1 if readers - alone else 0) + len(alone) + (1 if record else 0)
