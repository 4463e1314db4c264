"""
Drive backends: where the joint states come from and where the torques go.

The ring driver's pattern: a backend is one module with a class built as
``Backend(node, params, hooks)`` and a ``PARAMS`` list of the parameters it adds to the node,
registered by name in :data:`BACKENDS` (imported only when chosen). The backend owns the
device's cycle; each cycle it asks ``hooks.decide(q)`` for the set-points
(:class:`ethd_drive.torque_gate.Decision`) and hands a sample to ``hooks.publish``. Built-in:
``canopen`` (CiA 402 drives, :mod:`ethd_drive.canopen_backend`) and ``ros2_control`` (motors
behind a joint_state_broadcaster and a forward_command_controller,
:mod:`ethd_drive.ros2_control_backend`).
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

from ethd_device.plugins import plugin_class, plugin_params


class Sample(NamedTuple):
    """One cycle's joint state."""

    stamp_ns: int                  # when it was sampled (system clock)
    position: tuple[float, float]  # rad (NaN: the drive cannot act on it, see the node)
    velocity: tuple[float, float]  # rad/s
    effort: tuple[float, float]    # N.m, the set-point applied over the last cycle


class Hooks(Protocol):
    """What a backend calls on its node."""

    def decide(self, q: tuple[float, float]) -> Any:
        """The set-points of this cycle (a Decision)."""
        ...

    def publish(self, sample: Sample) -> None:
        """Publish one cycle's joint state."""
        ...


class DriveBackend(Protocol):
    """What the node needs of a backend once it is built."""

    def start(self) -> None:
        """Connect and start the cycle (the graph is ready)."""
        ...

    def status(self) -> dict[str, str]:
        """Key values for the node's diagnostics."""
        ...

    def close(self) -> None:
        """Quick stop, disable, release the hardware; called once when the node stops."""
        ...


#: name -> 'module:Class' of the built-in backends.
BACKENDS: dict[str, str] = {
    'canopen': 'ethd_drive.canopen_backend:CanopenBackend',
    'ros2_control': 'ethd_drive.ros2_control_backend:Ros2ControlBackend',
}


def backend_class(name: str) -> Any:
    """The class of backend ``name``."""
    return plugin_class(BACKENDS, name)


def backend_params(name: str) -> list[Any]:
    """The parameters backend ``name`` adds to the node (its module's ``PARAMS``)."""
    return plugin_params(BACKENDS, name)
