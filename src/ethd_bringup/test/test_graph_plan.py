"""The graph's processes as data: command lines and the real-time priority of each."""

from pathlib import Path

from ethd_bringup.graph_plan import graph_processes
from ethd_ros.node_main import PRIORITY_ENV

D = Path('/tmp/runs/fig12_smooth')


def test_composed_real_time_priorities():
    procs = {p.exe: p for p in graph_processes(D, 'realtime', deployment='composed',
                                               own=('estimator',))}
    assert list(procs) == ['record', 'composed', 'estimator', 'sim']
    assert procs['composed'].arguments == ('--nodes', 'ring_driver,virtual_env,controller')
    for loop in ('composed', 'sim'):  # SCHED_FIFO unless the environment names a priority
        assert procs[loop].env_additions({}) == {PRIORITY_ENV: '20'}
        assert procs[loop].env_additions({PRIORITY_ENV: '5'}) == {}
    # a node in its own process runs at normal priority, whatever the environment or the node's
    # own default (the estimator's SENSING_PRIORITY) says
    assert procs['estimator'].env_additions({PRIORITY_ENV: '20'}) == {PRIORITY_ENV: '0'}
    assert procs['estimator'].env_additions({}) == {PRIORITY_ENV: '0'}
    assert procs['estimator'].env_additions({PRIORITY_ENV: '0'}) == {}
    assert procs['record'].env_additions({}) == {}


def test_command_lines():
    procs = graph_processes(D, 'lockstep', namespace='left', deployment='separate')
    assert all(p.namespace == '/left' for p in procs)
    sim = procs[-1]
    assert sim.command_args() == ['--ros-args', '-r', '__ns:=/left', '--params-file',
                                  str(D / 'params.yaml')]
    rec = procs[0].command_args()
    assert rec.count('--ros-args') == 1 and rec[-3:] == ['--ros-args', '-r', '__ns:=/left']
    assert '--nice' not in rec  # lockstep: the recorder at normal priority
    root = graph_processes(D, 'realtime', deployment='separate')
    assert '--ros-args' not in root[0].command_args()  # the recorder: no ROS argument
    assert root[0].arguments[:2] == ('--nice', '5')
    # separate: no priority set from outside (the nodes ask for their own in real time)
    assert all(p.env_additions({}) == {} for p in root)


def test_drive_canopen_takes_the_sims_place():
    procs = {p.exe: p for p in graph_processes(D, 'realtime', deployment='composed',
                                               drive='canopen')}
    assert list(procs) == ['record', 'composed', 'drive', 'emulated_drives']  # emulated last
    assert (procs['drive'].pkg, procs['emulated_drives'].pkg) == ('ethd_drive', 'ethd_drive')
    assert procs['drive'].env_additions({}) == {PRIORITY_ENV: '20'}  # the loop, as the sim
    assert procs['emulated_drives'].env_additions({}) == {PRIORITY_ENV: '20'}
    sep = [p.exe for p in graph_processes(D, 'realtime', deployment='separate',
                                          drive='canopen')]
    assert sep[-2:] == ['drive', 'emulated_drives'] and 'sim' not in sep


def test_up_drive_refuses_lockstep_and_interactive():
    import pytest

    from ethd_bringup.up_options import up_drive
    from ethd_device.errors import ConfigError
    assert up_drive(None, 'lockstep') == 'topics'
    assert up_drive('canopen', 'realtime') == 'canopen'
    with pytest.raises(ConfigError, match='runs in real time'):
        up_drive('canopen', 'lockstep')
    with pytest.raises(ConfigError, match='interactive'):
        up_drive('canopen', 'realtime', interactive=True)
    with pytest.raises(ConfigError, match='drive must be one of'):
        up_drive('serial', 'realtime')
