"""
Ring backends: where the raw counts of the ring's sensors come from.

A backend is one module with a class built as ``Backend(node, params, publish)`` that calls
``publish(stamp_ns, counts)`` for every scan and has ``close()``, and a ``PARAMS`` list of
the parameters it adds to the node. Register it by name in :data:`BACKENDS` (module and class,
imported only when chosen) or with :func:`register_backend`; the node's ``backend``
parameter then accepts the name. ``sim`` and ``serial`` are the built-in ones.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

from ethd_device.plugins import plugin_class, plugin_params

#: Publish one scan: its sampling stamp (ns) and the raw counts of every sensor.
Publish = Callable[[int, Sequence[int]], None]


class RingBackend(Protocol):
    """What the node needs of a backend once it is built."""

    def close(self) -> None:
        """Release the hardware (port, thread); called once when the node stops."""
        ...


#: name -> 'module:Class' of the built-in backends.
BACKENDS: dict[str, str] = {
    'sim': 'ethd_ring_driver.sim_backend:SimBackend',
    'serial': 'ethd_ring_driver.serial_backend:SerialBackend',
}


def register_backend(name: str, target: str) -> None:
    """Make ``target`` ('module:Class') available as backend ``name``."""
    if ':' not in target:
        raise ValueError(f"backend target must be 'module:Class', got '{target}'")
    BACKENDS[name] = target


def backend_class(name: str) -> Any:
    """The class of backend ``name``."""
    return plugin_class(BACKENDS, name)


def backend_params(name: str) -> list[Any]:
    """The parameters backend ``name`` adds to the node (its module's ``PARAMS``)."""
    return plugin_params(BACKENDS, name)
