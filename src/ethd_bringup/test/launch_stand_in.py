"""
Stand-ins for ``launch`` and ``launch_ros`` that only record what a launch file declares.

Neither package is on PyPI (the development machines have no ``/opt/ros/jazzy``), so the
launch file's description is read with these: every action keeps its keyword arguments, a
:class:`LaunchConfiguration` reads the values :func:`evaluate` settled, and
:func:`node_command` builds a ``Node``'s command line the way ``launch_ros``'s ``Node`` does on
Jazzy (``launch_ros/actions/node.py``, ``Node.__init__`` and ``_perform_substitutions``): the
executable, ``arguments``, ``--ros-args`` + ``ros_arguments`` when these are given (even
empty), then its own ``--ros-args`` always, ``-r __node:=NAME``, ``-r __ns:=NAMESPACE``,
``--params-file FILE`` per parameters file and ``-r FROM:=TO`` per remapping.
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import importlib.util
from pathlib import Path
import sys
import types
from typing import Any


class Recorded:
    """An action, event or handler: its keyword arguments, nothing done."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args = args
        self.kwargs = kwargs

    def __getattr__(self, name: str) -> Any:
        try:
            return self.__dict__['kwargs'][name]
        except KeyError:
            raise AttributeError(name) from None


class LaunchDescription:
    def __init__(self, entities: list[Any]) -> None:
        self.entities = list(entities)


class DeclareLaunchArgument(Recorded):
    def __init__(self, name: str, **kwargs: Any) -> None:
        super().__init__(name=name, **kwargs)


class OpaqueFunction(Recorded):
    pass


class LaunchConfiguration:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: Any) -> str:
        return context.launch_configurations[self.name]


class Node(Recorded):
    pass


def _module(name: str, **members: Any) -> types.ModuleType:
    mod = types.ModuleType(name)
    mod.__dict__.update(members)
    return mod


@contextlib.contextmanager
def stand_ins() -> Iterator[None]:
    """``launch``, ``launch_ros`` and their submodules as the stand-ins, for the block."""
    mods = {
        'launch': _module('launch', LaunchDescription=LaunchDescription),
        'launch.actions': _module(
            'launch.actions', DeclareLaunchArgument=DeclareLaunchArgument,
            OpaqueFunction=OpaqueFunction, EmitEvent=type('EmitEvent', (Recorded,), {}),
            RegisterEventHandler=type('RegisterEventHandler', (Recorded,), {}),
            IncludeLaunchDescription=type('IncludeLaunchDescription', (Recorded,), {})),
        'launch.event_handlers': _module(
            'launch.event_handlers', OnProcessExit=type('OnProcessExit', (Recorded,), {})),
        'launch.events': _module('launch.events', Shutdown=type('Shutdown', (Recorded,), {})),
        'launch.launch_description_sources': _module(
            'launch.launch_description_sources',
            PythonLaunchDescriptionSource=type('PythonLaunchDescriptionSource', (Recorded,),
                                               {})),
        'launch.substitutions': _module('launch.substitutions',
                                        LaunchConfiguration=LaunchConfiguration),
        'launch_ros': _module('launch_ros'),
        'launch_ros.actions': _module('launch_ros.actions', Node=Node),
    }
    saved = {name: sys.modules.get(name) for name in mods}
    sys.modules.update(mods)
    try:
        yield
    finally:
        for name, mod in saved.items():
            if mod is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = mod


def load_launch_file(path: Path) -> types.ModuleType:
    """Import the launch file at ``path`` (inside :func:`stand_ins`)."""
    spec = importlib.util.spec_from_file_location(f'launch_file_{path.stem.split(".")[0]}',
                                                  path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def evaluate(description: LaunchDescription, given: dict[str, str]) -> list[Any]:
    """
    What the description's opaque functions return for the launch arguments ``given``.

    Every declared argument takes its given value or its default; one not declared, or a value
    outside the declared ``choices``, is refused as ``ros2 launch`` refuses it.
    """
    declared = [e for e in description.entities if isinstance(e, DeclareLaunchArgument)]
    names = {d.name for d in declared}
    unknown = set(given) - names
    if unknown:
        raise ValueError(f'not declared: {sorted(unknown)}')
    values = {}
    for d in declared:
        value = given.get(d.name, d.kwargs.get('default_value'))
        choices = d.kwargs.get('choices')
        if choices is not None and value not in choices:
            raise ValueError(f"argument '{d.name}': '{value}' not one of {choices}")
        values[d.name] = value
    context = types.SimpleNamespace(launch_configurations=values)
    actions = []
    for e in description.entities:
        if isinstance(e, OpaqueFunction):
            actions += e.function(context)
    return actions


def node_command(node: Node, executable: str) -> list[str]:
    """``node``'s command line as ``launch_ros``'s ``Node`` builds it (Jazzy)."""
    k = node.kwargs
    cmd = [executable, *(k.get('arguments') or [])]
    if k.get('ros_arguments') is not None:
        cmd += ['--ros-args', *k['ros_arguments']]
    cmd.append('--ros-args')
    if k.get('name') is not None:
        cmd += ['-r', f"__node:={k['name']}"]
    if k.get('namespace') is not None:
        ns = k['namespace']
        cmd += ['-r', f"__ns:={ns if ns.startswith('/') else '/' + ns}"]
    for params in k.get('parameters') or []:
        cmd += ['--params-file', str(params)]
    for src, dst in k.get('remappings') or []:
        cmd += ['-r', f'{src}:={dst}']
    return cmd
