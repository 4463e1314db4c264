"""
Registries of plug-ins named 'module:Attribute' (the ring driver's and the drive's backends).

Pure: no rclpy. The module is imported only when a plug-in is asked for, so a backend's
dependencies (a serial port library, a CAN stack) load only where that backend runs.
"""

from __future__ import annotations

import importlib
from typing import Any

from ethd_device.errors import ConfigError


def _module(registry: dict[str, str], name: str, what: str) -> Any:
    try:
        module, _ = registry[name].split(':')
    except KeyError:
        raise ConfigError(f"{what} '{name}': not one of {', '.join(registry)}") from None
    return importlib.import_module(module)


def plugin_class(registry: dict[str, str], name: str, what: str = 'backend') -> Any:
    """
    The attribute ``registry[name]`` names, its module imported.

    :raises ConfigError: ``name`` is not in ``registry``.
    """
    return getattr(_module(registry, name, what), registry[name].split(':')[1])


def plugin_params(registry: dict[str, str], name: str, what: str = 'backend') -> list[Any]:
    """
    The parameters plug-in ``name`` adds to its node: its module's ``PARAMS`` ([] if none).

    :raises ConfigError: ``name`` is not in ``registry``.
    """
    return list(getattr(_module(registry, name, what), 'PARAMS', []))
