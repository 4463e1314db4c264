"""
``ros2 launch ethd_bringup ethd_up.launch.py scenario:=fig12_smooth timing:=lockstep out:=runs``.

The ROS-install twin of ``ethd up``, with its options as launch arguments: ``scenario``,
``timing`` (lockstep, realtime; default as ``ethd up``: lockstep, real time when interactive),
``interactive:=true`` (the finger target from ``ethd teleop`` or RViz, until Ctrl-C, like
``ethd up --interactive``), ``profile`` (default, paper), ``set`` (``--set`` overrides, space
separated, shell quoting: ``set:="duration=9 controller.mode=switch"``), ``namespace``,
``deployment``, ``out``, ``storage``, ``record``, ``drive`` (topics, canopen: the drive node and
the emulated CiA 402 drives in the sim's place, real time only) and ``device_file``. It writes
``<out>/<scenario>/{scenario.yaml, params.yaml}`` and declares the processes with the same
code as ``ethd up`` (:func:`ethd_bringup.graph_run.prepare_up`,
:func:`ethd_bringup.graph_plan.graph_processes`), and shuts everything down (SIGINT) when the
sim ends: when it has played the scenario, or, interactive, at Ctrl-C. Unlike ``ethd up`` it
neither checks for another graph in the namespace first nor analyses the bag: run
``ethd analyze <out>/<scenario>/bag`` afterwards.
"""

import os
from pathlib import Path
import shlex

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

#: launch's spellings of a boolean argument
TRUE, FALSE = ('true', 'True', '1'), ('false', 'False', '0')


def _flag(name, context):
    """The boolean launch argument ``name``."""
    value = LaunchConfiguration(name).perform(context)
    if value not in TRUE + FALSE:
        raise ValueError(f'{name}:={value}: expected true or false')
    return value in TRUE


def _graph(context):
    from ethd_bag.schema import normalise_namespace
    from ethd_bringup.graph_plan import graph_processes
    from ethd_bringup.graph_run import prepare_up
    from ethd_bringup.nodes import resolve_deployment
    from ethd_bringup.process import dds_profile_env
    from ethd_bringup.up_options import scenario_overrides, up_drive, up_scenario, up_timing

    def arg(name):
        return LaunchConfiguration(name).perform(context)
    interactive = _flag('interactive', context)
    record = _flag('record', context)
    timing = up_timing(arg('timing'), interactive)
    drive = up_drive(arg('drive'), timing, interactive)
    ns = normalise_namespace(arg('namespace'))
    deployment = resolve_deployment(arg('deployment'))
    overrides = scenario_overrides(arg('profile'), shlex.split(arg('set')))
    _, d = prepare_up(up_scenario(arg('scenario'), interactive, 'fig12_smooth'),
                      Path(arg('out')), timing, overrides, namespace=ns, deployment=deployment,
                      interactive=interactive, record=record, drive=drive,
                      device_file=arg('device_file'))
    profile = dds_profile_env()  # the graph's Fast DDS profile (a 4 s lease) unless one is set
    actions = []
    for p in graph_processes(d, timing, arg('storage'), record, ns, deployment, drive=drive):
        # Node writes the one --ros-args itself, then -r __ns:= (namespace), --params-file
        actions.append(Node(package=p.pkg, executable=p.exe, arguments=list(p.arguments),
                            namespace=p.namespace or None,
                            parameters=[p.params_file] if p.params_file else None,
                            output='screen',
                            additional_env={**profile, **p.env_additions(os.environ)}))
    sim = actions[-1]  # the sim, or the emulated drives (--drive canopen)
    actions.append(RegisterEventHandler(OnProcessExit(
        target_action=sim, on_exit=[EmitEvent(event=Shutdown(reason='the sim ended'))])))
    return actions


def generate_launch_description():
    """The launch description: ``ethd up``'s options as arguments, then the graph."""
    from ethd_bringup.nodes import DEPLOYMENTS, SEPARATE_MIN_CORES
    from ethd_bringup.up_options import DRIVES, INTERACTIVE_SCENARIO, TIMINGS
    from ethd_sim.profiles import profile_names
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='',
                              description='bundled scenario name or YAML path (default: '
                                          f'fig12_smooth, interactive: {INTERACTIVE_SCENARIO})'),
        DeclareLaunchArgument('timing', default_value='', choices=['', *TIMINGS],
                              description='lockstep (sim time) or realtime (default: lockstep, '
                                          'realtime when interactive)'),
        DeclareLaunchArgument('interactive', default_value='false', choices=[*TRUE, *FALSE],
                              description='the finger target from ethd/operator_target (ethd '
                                          'teleop) and /clicked_point, until Ctrl-C'),
        DeclareLaunchArgument('profile', default_value='', choices=['', *profile_names()],
                              description="hardware profile (default: the scenario's own "
                                          "'profile' key, else default)"),
        DeclareLaunchArgument('set', default_value='',
                              description='scenario overrides KEY=VALUE, space separated '
                                          '(shell quoting), over the profile and the file'),
        DeclareLaunchArgument('out', default_value='ethd_runs', description='output directory'),
        DeclareLaunchArgument('storage', default_value='mcap', choices=['mcap', 'sqlite3'],
                              description='bag storage'),
        DeclareLaunchArgument('record', default_value='true', choices=[*TRUE, *FALSE],
                              description='record a bag'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='ROS namespace of the whole graph, e.g. /left'),
        DeclareLaunchArgument('deployment', default_value='auto', choices=list(DEPLOYMENTS),
                              description='separate (a process per node), composed (the four '
                                          'processing nodes in one), auto (composed below '
                                          f'{SEPARATE_MIN_CORES} cores)'),
        DeclareLaunchArgument('drive', default_value='topics', choices=list(DRIVES),
                              description="the motors: the sim's topics, or CiA 402 drives "
                                          'over CANopen (the drive node and the emulated '
                                          'drives; real time only)'),
        DeclareLaunchArgument('device_file', default_value='',
                              description='drive:=canopen: the device file (default: the '
                                          'bundled emulated device)'),
        OpaqueFunction(function=_graph),
    ])
