"""
Declared, described, validated node parameters.

Each node lists its parameters as :class:`Param` specs: a default (whose type is the
parameter's type), a description that names the unit, a range or a set of choices, and whether
it is ``read_only`` (structural: fixed at start-up). :class:`NodeParams` declares them with
proper descriptors (so ``ros2 param describe`` shows ranges), checks every change (type, NaN/inf,
range, choices, array length, then the node's own cross-checks), rejects a bad change with a
reason and no effect, and hands accepted changes to the node. ``use_sim_time`` is fixed once
the node runs: a change at run time is refused (the node's clock, its input ages and its
watchdogs would jump to another time base, or stop with no ``/clock``); set it at start-up.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import math
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from ethd_device.errors import ConfigError


@dataclass(frozen=True)
class Param:
    """Specification of one parameter."""

    name: str
    default: Any
    description: str                    # says the unit
    lo: float | None = None             # inclusive range (numbers, and each array element)
    hi: float | None = None
    choices: tuple[str, ...] = ()       # allowed strings
    read_only: bool = False
    length: int | None = None           # arrays: required number of elements

    def descriptor(self) -> ParameterDescriptor:
        """The ROS descriptor."""
        d = ParameterDescriptor(description=self.description, read_only=self.read_only)
        notes = []
        if self.choices:
            notes.append('one of: ' + ', '.join(self.choices))
        if self.length is not None:
            notes.append(f'{self.length} elements')
        if self.lo is not None and self.hi is not None and not isinstance(self.default, list):
            if isinstance(self.default, bool):
                pass
            elif isinstance(self.default, int):
                d.integer_range = [IntegerRange(from_value=int(self.lo), to_value=int(self.hi),
                                                step=0)]
            elif isinstance(self.default, float):
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(self.lo), to_value=float(self.hi), step=0.0)]
        elif self.lo is not None or self.hi is not None:
            notes.append(f'range [{self.lo}, {self.hi}]')
        d.additional_constraints = '; '.join(notes)
        return d

    def check(self, value: Any) -> str | None:
        """Reason why ``value`` is not acceptable, or None."""
        values = list(value) if isinstance(value, (list, tuple)) else [value]
        if self.length is not None and len(values) != self.length:
            return f'{self.name}: expected {self.length} values, got {len(values)}'
        for v in values:
            if isinstance(v, float) and not math.isfinite(v):
                return f'{self.name}: must be finite, got {v}'
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                if self.lo is not None and v < self.lo:
                    return f'{self.name}: {v} is below the minimum {self.lo}'
                if self.hi is not None and v > self.hi:
                    return f'{self.name}: {v} is above the maximum {self.hi}'
        if self.choices and value not in self.choices:
            return f"{self.name}: '{value}' is not one of {', '.join(self.choices)}"
        return None


def _plain(value: Any) -> Any:
    """Parameter value as plain Python (arrays as lists)."""
    if hasattr(value, 'tolist'):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return list(value)
    return value


class NodeParams:
    """The declared parameters of one node, with validation and change hand-off."""

    def __init__(self, node: Node, specs: list[Param],
                 validate: Callable[[dict[str, Any]], None] | None = None,
                 apply: Callable[[dict[str, Any], set[str]], None] | None = None) -> None:
        """
        Declare ``specs`` on ``node`` and check the start-up values.

        :param validate: raises ConfigError/ValueError (the reason) for an unacceptable set of
            values (all parameters, with the proposed change merged in).
        :param apply: called with all values and the changed names after a change is accepted.
        :raises ConfigError: a start-up value (e.g. from ``-p`` or a params file) is invalid.
        """
        self.node = node
        self.specs = {s.name: s for s in specs}
        self._validate = validate
        self._apply = apply
        for s in specs:
            node.declare_parameter(s.name, s.default, s.descriptor())
        self.values: dict[str, Any] = {
            s.name: _plain(node.get_parameter(s.name).value) for s in specs}
        for s in specs:
            reason = s.check(self.values[s.name])
            if reason:
                raise ConfigError(reason)
        if validate is not None:
            try:
                validate(dict(self.values))
            except (ConfigError, ValueError) as exc:
                raise ConfigError(str(exc)) from None
        self._proposed: dict[str, Any] | None = None
        self._use_sim_time = node.get_parameter('use_sim_time').value \
            if node.has_parameter('use_sim_time') else False
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._on_post_set)

    def __getitem__(self, name: str) -> Any:
        """Current value."""
        return self.values[name]

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        merged = dict(self.values)
        for p in params:
            if p.name == 'use_sim_time' and p.value != self._use_sim_time:
                return self._reject('use_sim_time: cannot change while the node runs (the '
                                    'clock of its watchdogs would change); set it at start-up')
            spec = self.specs.get(p.name)
            if spec is None:  # other parameters this helper does not own
                continue
            value = _plain(p.value)
            reason = spec.check(value)
            if reason:
                return self._reject(reason)
            merged[p.name] = value
        if self._validate is not None:
            try:
                self._validate(dict(merged))
            except (ConfigError, ValueError) as exc:
                return self._reject(str(exc))
        self._proposed = merged
        return SetParametersResult(successful=True)

    def _reject(self, reason: str) -> SetParametersResult:
        self.node.get_logger().warning(f'parameter change rejected: {reason}')
        return SetParametersResult(successful=False, reason=reason)

    def _on_post_set(self, params: list[Parameter]) -> None:
        if self._proposed is None:
            return
        changed = {n for n, v in self._proposed.items() if v != self.values.get(n)}
        old = self.values
        self.values, self._proposed = self._proposed, None
        for name in sorted(changed):
            self.node.get_logger().info(f'parameter {name}: {old[name]!r} -> '
                                        f'{self.values[name]!r}')
        if changed and self._apply is not None:
            self._apply(dict(self.values), changed)

