"""
``ethd param get|set|list|describe|dump NODE ...``: parameters of any ROS 2 node.

It goes through the standard parameter services (``<node>/get_parameters`` etc.), like
``ros2 param``.

Values on the command line are read as YAML, as ``ros2 param set`` does: ``5`` is an integer,
``5.0`` a double, ``true`` a bool, ``[20.0, 15.0]`` a double array, anything else a string.
"""

from __future__ import annotations

import sys
from typing import Any

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
import yaml

from ethd_device.errors import EthdError

TYPE_NAMES = {ParameterType.PARAMETER_BOOL: 'bool', ParameterType.PARAMETER_INTEGER: 'integer',
              ParameterType.PARAMETER_DOUBLE: 'double', ParameterType.PARAMETER_STRING: 'string',
              ParameterType.PARAMETER_BYTE_ARRAY: 'byte array',
              ParameterType.PARAMETER_BOOL_ARRAY: 'bool array',
              ParameterType.PARAMETER_INTEGER_ARRAY: 'integer array',
              ParameterType.PARAMETER_DOUBLE_ARRAY: 'double array',
              ParameterType.PARAMETER_STRING_ARRAY: 'string array',
              ParameterType.PARAMETER_NOT_SET: 'not set'}


class ParamError(EthdError):
    """A parameter request failed (no such node, service timeout, refused)."""


def to_value(text: str) -> ParameterValue:
    """A command-line string as a ParameterValue (YAML typing, like ros2 param set)."""
    try:
        v = yaml.safe_load(text)
    except yaml.YAMLError:
        v = text
    pv = ParameterValue()
    if isinstance(v, bool):
        pv.type, pv.bool_value = ParameterType.PARAMETER_BOOL, v
    elif isinstance(v, int):
        pv.type, pv.integer_value = ParameterType.PARAMETER_INTEGER, v
    elif isinstance(v, float):
        pv.type, pv.double_value = ParameterType.PARAMETER_DOUBLE, v
    elif isinstance(v, list) and v and all(isinstance(x, bool) for x in v):
        pv.type, pv.bool_array_value = ParameterType.PARAMETER_BOOL_ARRAY, v
    elif isinstance(v, list) and v and all(isinstance(x, int) and not isinstance(x, bool)
                                           for x in v):
        pv.type, pv.integer_array_value = ParameterType.PARAMETER_INTEGER_ARRAY, v
    elif isinstance(v, list) and v and all(isinstance(x, (int, float)) and
                                           not isinstance(x, bool) for x in v):
        pv.type, pv.double_array_value = ParameterType.PARAMETER_DOUBLE_ARRAY, \
            [float(x) for x in v]
    elif isinstance(v, list) and v and all(isinstance(x, str) for x in v):
        pv.type, pv.string_array_value = ParameterType.PARAMETER_STRING_ARRAY, v
    else:
        pv.type, pv.string_value = ParameterType.PARAMETER_STRING, text
    return pv


def from_value(pv: ParameterValue) -> Any:
    """Plain Python value of a ParameterValue (None when not set)."""
    t = pv.type
    return {
        ParameterType.PARAMETER_BOOL: lambda: pv.bool_value,
        ParameterType.PARAMETER_INTEGER: lambda: pv.integer_value,
        ParameterType.PARAMETER_DOUBLE: lambda: pv.double_value,
        ParameterType.PARAMETER_STRING: lambda: pv.string_value,
        ParameterType.PARAMETER_BYTE_ARRAY: lambda: list(pv.byte_array_value),
        ParameterType.PARAMETER_BOOL_ARRAY: lambda: list(pv.bool_array_value),
        ParameterType.PARAMETER_INTEGER_ARRAY: lambda: list(pv.integer_array_value),
        ParameterType.PARAMETER_DOUBLE_ARRAY: lambda: list(pv.double_array_value),
        ParameterType.PARAMETER_STRING_ARRAY: lambda: list(pv.string_array_value),
    }.get(t, lambda: None)()


class ParamClient:
    """Calls the parameter services of one remote node."""

    def __init__(self, node: Any, target: str, timeout: float = 5.0,
                 executor: Any = None) -> None:
        """
        Talk to ``target``'s parameter services.

        :param target: node name, with or without the leading '/'.
        :param executor: the executor ``node`` is spun by, if any (else rclpy's global one).
        :raises ParamError: ``target`` is not a valid ROS node name.
        """
        from rclpy.exceptions import NameValidationException
        from rclpy.validate_full_topic_name import validate_full_topic_name
        self.node = node
        self.target = target if target.startswith('/') else '/' + target
        try:
            validate_full_topic_name(f'{self.target}/get_parameters', is_service=True)
        except NameValidationException as exc:
            why = str(exc).splitlines()[0].split(': ', 1)[-1].rstrip(':')
            raise ParamError(f'node {target!r}: not a valid ROS node name ({why})') from None
        self.timeout = timeout
        self.executor = executor

    def _call(self, srv_type: type, name: str, request: Any) -> Any:
        import rclpy
        client = self.node.create_client(srv_type, f'{self.target}/{name}')
        try:
            if not client.wait_for_service(timeout_sec=self.timeout):
                raise ParamError(f'node {self.target} not found (no {name} service within '
                                 f'{self.timeout:g} s)')
            future = client.call_async(request)
            rclpy.spin_until_future_complete(self.node, future, executor=self.executor,
                                             timeout_sec=self.timeout)
            if not future.done() or future.result() is None:
                raise ParamError(f'{self.target}/{name}: no answer within {self.timeout:g} s')
            return future.result()
        finally:
            self.node.destroy_client(client)

    def list(self) -> list[str]:
        """Names of every parameter."""
        res = self._call(ListParameters, 'list_parameters', ListParameters.Request(depth=0))
        return sorted(res.result.names)

    def get(self, names: list[str]) -> dict[str, Any]:
        """Values (None: not set / undeclared; a node answers nothing if one is undeclared)."""
        res = self._call(GetParameters, 'get_parameters', GetParameters.Request(names=names))
        values = list(res.values)
        if len(values) != len(names):
            return {n: None for n in names}
        return {n: from_value(v) for n, v in zip(names, values)}

    def set(self, name: str, text: str) -> tuple[bool, str]:
        """Set one parameter from its command-line text; (successful, reason)."""
        req = SetParameters.Request(parameters=[Parameter(name=name, value=to_value(text))])
        res = self._call(SetParameters, 'set_parameters', req)
        r = res.results[0]
        return r.successful, r.reason

    def describe(self, names: list[str]) -> list[Any]:
        """ParameterDescriptors."""
        res = self._call(DescribeParameters, 'describe_parameters',
                         DescribeParameters.Request(names=names))
        return list(res.descriptors)


def run(action: str, target: str, rest: list[str], timeout: float = 5.0) -> int:
    """Do one ``ethd param`` action, printing like ``ros2 param``; the exit code."""
    import rclpy
    rclpy.init()
    node = rclpy.create_node('ethd_param_client')
    try:
        pc = ParamClient(node, target, timeout)
        if action == 'list':
            for n in pc.list():
                print(f'  {n}')
        elif action == 'get':
            if not rest:
                raise ParamError('ethd param get NODE NAME...')
            for n, v in pc.get(rest).items():
                if v is None:
                    print(f"Parameter '{n}' not set", file=sys.stderr)
                    return 1
                print(f'{n}: {v!r}' if len(rest) > 1 else f'{v!r}')
        elif action == 'set':
            if len(rest) != 2:
                raise ParamError('ethd param set NODE NAME VALUE')
            ok, reason = pc.set(rest[0], rest[1])
            if not ok:  # one line, on stderr; exit 1: the node refused
                if 'undeclared parameter' in reason:
                    reason = f'{pc.target} has no parameter {rest[0]!r}'
                print(f'Setting parameter failed: {reason}', file=sys.stderr)
                return 1
            print('Set parameter successful')
        elif action == 'describe':
            names = rest or pc.list()
            for d in pc.describe(names):
                rng = ''
                if d.floating_point_range:
                    r = d.floating_point_range[0]
                    rng = f' [{r.from_value:g}, {r.to_value:g}]'
                elif d.integer_range:
                    r = d.integer_range[0]
                    rng = f' [{r.from_value}, {r.to_value}]'
                extra = f'; {d.additional_constraints}' if d.additional_constraints else ''
                ro = ' (read-only)' if d.read_only else ''
                print(f'{d.name}: {TYPE_NAMES.get(d.type, "?")}{rng}{ro}: {d.description}'
                      f'{extra}')
        elif action == 'dump':
            values = pc.get(pc.list())
            print(yaml.safe_dump({target.lstrip('/'): {'ros__parameters': values}},
                                 sort_keys=True), end='')
        else:
            raise ParamError(f"unknown action '{action}' (get, set, list, describe, dump)")
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
