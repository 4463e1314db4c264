"""
``ethd_up.launch.py`` declares what ``ethd up`` starts, with ``ethd up``'s options.

Read with stand-ins of ``launch`` / ``launch_ros`` that record the declared arguments and
actions (``launch_stand_in``: neither package is on PyPI). For every combination of timing,
interactive, profile, namespace and deployment: the executables (installed), the command
lines (exactly ``ethd up``'s, one ``--ros-args`` each, as ``launch_ros``'s ``Node`` builds
them), the params file and what it holds, the environment, and the shutdown when the sim ends.
"""

from __future__ import annotations

import itertools
from pathlib import Path

from launch_stand_in import Node, evaluate, load_launch_file, node_command, stand_ins
import pytest
import yaml

from ethd_bringup.graph_plan import graph_processes
from ethd_bringup.process import DDS_PROFILE_ENV, dds_profile, find_executable
from ethd_ros.node_main import PRIORITY_ENV

LAUNCH = Path(__file__).resolve().parents[1] / 'launch' / 'ethd_up.launch.py'
OLD_NAME = Path(__file__).resolve().parents[2] / 'ethd_tools' / 'launch' / 'ethd_up.launch.py'
ARGUMENTS = {'scenario', 'timing', 'interactive', 'profile', 'set', 'out', 'storage', 'record',
             'namespace', 'deployment', 'drive', 'device_file'}


@pytest.fixture
def launch_file(monkeypatch):
    """The launch file's module, read with the stand-ins; no DDS profile or priority set."""
    monkeypatch.delenv(DDS_PROFILE_ENV, raising=False)
    monkeypatch.delenv(PRIORITY_ENV, raising=False)
    with stand_ins():
        yield load_launch_file(LAUNCH)


def _launch(mod, **given):
    actions = evaluate(mod.generate_launch_description(), given)
    nodes = [a for a in actions if isinstance(a, Node)]
    return nodes, [a for a in actions if not isinstance(a, Node)]


def test_declares_ethd_ups_options(launch_file):
    declared = {e.name: e for e in launch_file.generate_launch_description().entities
                if type(e).__name__ == 'DeclareLaunchArgument'}
    assert set(declared) == ARGUMENTS
    assert {'default', 'paper'} <= set(declared['profile'].choices)
    assert {'lockstep', 'realtime'} <= set(declared['timing'].choices)
    assert {'auto', 'separate', 'composed'} == set(declared['deployment'].choices)
    assert {'topics', 'canopen'} == set(declared['drive'].choices)
    assert all(d.description for d in declared.values())


COMBOS = list(itertools.product(('lockstep', 'realtime'), (False, True), ('', 'paper'),
                                ('', '/left'), ('separate', 'composed')))


@pytest.mark.parametrize('timing, interactive, profile, ns, deployment', COMBOS)
def test_each_combination_starts_what_ethd_up_starts(launch_file, tmp_path, timing,
                                                     interactive, profile, ns, deployment):
    out = tmp_path / 'runs'
    nodes, rest = _launch(launch_file, timing=timing, interactive=str(interactive).lower(),
                          profile=profile, namespace=ns, deployment=deployment, out=str(out))
    d = out / ('interactive' if interactive else 'fig12_smooth')
    exes = [(n.package, n.executable) for n in nodes]
    middle = [('ethd_bringup', 'composed')] if deployment == 'composed' else [
        ('ethd_ring_driver', 'ring_driver'), ('ethd_estimator', 'estimator'),
        ('ethd_virtual_env', 'virtual_env'), ('ethd_controller', 'controller')]
    assert exes == [('ethd_tools', 'record'), *middle, ('ethd_sim', 'sim')]
    # ethd up's processes for the same run directory, command line for command line
    plan = graph_processes(d, timing, namespace=ns, deployment=deployment)
    for node, proc in zip(nodes, plan, strict=True):
        exe = str(find_executable(node.package, node.executable))
        cmd = node_command(node, exe)
        # (Node ends with a bare --ros-args where ethd up has no ROS argument: the same)
        assert (cmd[:-1] if cmd[-1] == '--ros-args' else cmd) == [exe, *proc.command_args()]
        assert cmd.count('--ros-args') == 1, cmd
        assert node.kwargs.get('ros_arguments') is None
        assert '--ros-args' not in node.arguments
        ros = cmd[cmd.index('--ros-args') + 1:]
        assert (['-r', f'__ns:={ns}'] == ros[:2]) == bool(ns), cmd
        if node.executable == 'record':
            assert node.kwargs.get('parameters') is None
            assert str(d / 'bag') in cmd and str(d / 'scenario.yaml') in cmd
            assert cmd[cmd.index('--stamps') + 1] == (
                'header' if timing == 'lockstep' else 'receive')
            assert cmd[cmd.index('--reliability') + 1] == (
                'reliable' if timing == 'lockstep' else 'best_effort')
            assert ('--nice' in cmd) == (timing == 'realtime')
        else:
            assert node.parameters == [str(d / 'params.yaml')]
        env = node.additional_env
        assert env[DDS_PROFILE_ENV] == str(dds_profile())
        loop = node.executable in ('composed', 'sim')
        fifo = timing == 'realtime' and deployment == 'composed' and loop
        assert env.get(PRIORITY_ENV) == ('20' if fifo else None), node.executable
    params = yaml.safe_load((d / 'params.yaml').read_text())
    sim = params[f'{ns}/ethd_sim' if ns else 'ethd_sim']['ros__parameters']
    assert sim['timing'] == timing
    assert sim['exit_when_done'] is not interactive
    assert sim.get('interactive', False) is interactive
    scenario = yaml.safe_load((d / 'scenario.yaml').read_text())
    assert scenario.get('profile', 'default') == (profile or 'default')
    # everything stops when the sim ends (played, or interactive: stopped)
    [handler] = rest
    assert handler.args[0].target_action is nodes[-1]
    assert type(handler.args[0].on_exit[0].event).__name__ == 'Shutdown'


def test_defaults_are_ethd_ups(launch_file, tmp_path):
    nodes, _ = _launch(launch_file, out=str(tmp_path))
    assert (tmp_path / 'fig12_smooth' / 'params.yaml').is_file()
    sim = yaml.safe_load((tmp_path / 'fig12_smooth' / 'params.yaml').read_text())['ethd_sim']
    assert sim['ros__parameters']['timing'] == 'lockstep'
    # interactive without a timing: real time, as ethd up --interactive
    _launch(launch_file, out=str(tmp_path / 'i'), interactive='true')
    sim = yaml.safe_load((tmp_path / 'i' / 'interactive' / 'params.yaml').read_text())
    assert sim['ethd_sim']['ros__parameters']['timing'] == 'realtime'


def test_set_overrides_go_over_the_profile(launch_file, tmp_path):
    _launch(launch_file, out=str(tmp_path), profile='paper',
            set="duration=2 controller.mode=switch 'name=fig12_smooth'")
    scenario = yaml.safe_load((tmp_path / 'fig12_smooth' / 'scenario.yaml').read_text())
    assert scenario['duration'] == 2
    assert scenario['controller']['mode'] == 'switch'
    assert scenario['profile'] == 'paper'


def test_bad_values_are_refused(launch_file, tmp_path):
    with pytest.raises(ValueError, match='profile'):
        _launch(launch_file, out=str(tmp_path), profile='nope')
    with pytest.raises(ValueError, match='interactive'):
        _launch(launch_file, out=str(tmp_path), interactive='yes')
    with pytest.raises(Exception, match='not-a-key'):
        _launch(launch_file, out=str(tmp_path), set='not-a-key=1')


def test_the_old_name_includes_it(monkeypatch):
    with stand_ins():
        mod = load_launch_file(OLD_NAME)
        [include] = mod.generate_launch_description().entities
    source = include.args[0]
    assert Path(source.args[0]).name == 'ethd_up.launch.py'
    assert 'ethd_bringup' in source.args[0]


def test_drive_canopen_starts_the_drive_node_and_the_emulated_drives(launch_file, tmp_path):
    out = tmp_path / 'runs'
    nodes, rest = _launch(launch_file, timing='realtime', drive='canopen',
                          deployment='composed', out=str(out))
    exes = [(n.package, n.executable) for n in nodes]
    assert exes == [('ethd_tools', 'record'), ('ethd_bringup', 'composed'),
                    ('ethd_drive', 'drive'), ('ethd_drive', 'emulated_drives')]
    params = yaml.safe_load((out / 'fig12_smooth' / 'params.yaml').read_text())
    drive = params['ethd_drive']['ros__parameters']
    emu = params['ethd_drive_emulator']['ros__parameters']
    assert drive['backend'] == 'canopen' and drive['bus_port'] == emu['bus_port']
    assert drive['wait_for_nodes'] == params['ethd_sim']['ros__parameters']['wait_for_nodes']
    assert emu['scenario'].endswith('scenario.yaml') and emu['exit_when_done'] is True
    # the run ends with the emulated drives
    handler = next(a for a in rest if type(a).__name__ == 'RegisterEventHandler')
    assert handler.args[0].target_action is nodes[-1]
    with pytest.raises(Exception, match='runs in real time'):
        _launch(launch_file, timing='lockstep', drive='canopen', out=str(tmp_path / 'x'))
