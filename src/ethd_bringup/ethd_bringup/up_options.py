"""
What ``ethd up``'s options mean, for ``ethd up`` and ``ethd_up.launch.py`` alike.

The command line and the launch file read their options their own way (argparse, launch
arguments) and hand them to these functions: the scenario and timing an interactive run gets,
the profile as a scenario override under the ``--set`` ones, the interactive sim's parameters.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ethd_device.errors import ConfigError

#: the graph's two timings: sim time step by step, or the wall clock
TIMINGS = ('lockstep', 'realtime')
#: the paths to the motors: the sim's topics, or CiA 402 drives over CANopen (emulated)
DRIVES = ('topics', 'canopen')
#: the scenario of an interactive run given none: the paper's wall, the finger from outside
INTERACTIVE_SCENARIO = 'interactive'


def up_timing(timing: str | None, interactive: bool) -> str:
    """
    The timing of a run: ``timing``, or by default lockstep (real time when interactive).

    :raises ConfigError: not one of :data:`TIMINGS`.
    """
    if not timing:
        return 'realtime' if interactive else 'lockstep'
    if timing not in TIMINGS:
        raise ConfigError(f"timing must be one of {', '.join(TIMINGS)}, got '{timing}'")
    return timing


def up_drive(drive: str | None, timing: str, interactive: bool = False) -> str:
    """
    The path to the motors: ``drive`` (default ``topics``); ``canopen`` runs in real time only.

    :raises ConfigError: an unknown drive, or ``canopen`` in lockstep or interactive.
    """
    drive = drive or 'topics'
    if drive not in DRIVES:
        raise ConfigError(f"drive must be one of {', '.join(DRIVES)}, got '{drive}'")
    if drive == 'canopen' and timing != 'realtime':
        raise ConfigError('--drive canopen runs in real time (--realtime): the drives keep '
                          'their own cycle, they cannot wait for a lockstep graph')
    if drive == 'canopen' and interactive:
        raise ConfigError('--drive canopen plays a scenario (the emulated drives carry its '
                          'physics): --interactive is not supported with it')
    return drive


def up_scenario(scenario: str | None, interactive: bool, default: str | None = None) -> str:
    """
    The scenario of a run: ``scenario``, else the interactive one, else ``default``.

    Interactive without a scenario: :data:`INTERACTIVE_SCENARIO`.

    :raises ConfigError: none given and no default.
    """
    name = scenario or (INTERACTIVE_SCENARIO if interactive else default)
    if not name:
        raise ConfigError('give a SCENARIO (or --interactive)')
    return name


def scenario_overrides(profile: str | None, sets: Sequence[str]) -> list[str]:
    """``profile`` as the override ``profile=NAME``, before (so under) the ``sets``."""
    return ([f'profile={profile}'] if profile else []) + list(sets)


def interactive_params(param_overrides: dict[str, dict[str, Any]] | None = None
                       ) -> dict[str, dict[str, Any]]:
    """
    ``param_overrides`` with the interactive sim's.

    The finger target comes from outside (``ethd/operator_target``, ``/clicked_point``), and
    the sim does not end when the scenario is played.
    """
    out = {**(param_overrides or {})}
    out['ethd_sim'] = {**out.get('ethd_sim', {}), 'interactive': True, 'exit_when_done': False}
    return out
