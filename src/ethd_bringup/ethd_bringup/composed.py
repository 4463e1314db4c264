"""
Several of the graph's nodes in one process (``ros2 run ethd_bringup composed``).

ROS 2 composition for the Python nodes: the same node classes as the five executables, each
its own rclpy node with its name, parameters (from the same params file) and topics, on one
EventsExecutor. With the in-process bus (default; ``--no-local-bus`` to turn it off) the
messages between the nodes of the process are handed over as objects, so the estimator ->
virtual env -> controller chain runs in one callback, and every message still goes out over
DDS for the sim, the recorder and any tool.

    composed [--nodes ring_driver,estimator,virtual_env,controller] [--no-local-bus]
             [--ros-args ...]

``--nodes`` lists executables of :data:`ethd_bringup.nodes.GRAPH` and ``sim``; the default is
the control side (the four nodes without the sim: on a real device the sim's place is the motor
driver's, a process of its own). The sim's torque input is never served in-process, so a sim
composed with the others still waits for its torque in lockstep without recursing.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import importlib
import sys

from rclpy.node import Node
from rclpy.utilities import remove_ros_args

from ethd_ros.node_main import run_nodes

#: executable -> 'module:NodeClass', in the order the nodes are built (publishers of the
#: chain before their subscribers, so the in-process bus finds them).
NODE_CLASSES = {
    'ring_driver': 'ethd_ring_driver.ring_driver_node:RingDriverNode',
    'estimator': 'ethd_estimator.estimator_node:EstimatorNode',
    'virtual_env': 'ethd_virtual_env.virtual_env_node:VirtualEnvNode',
    'controller': 'ethd_controller.controller_node:ControllerNode',
    'sim': 'ethd_sim.sim_node:SimNode',
}
CONTROL_NODES = ('ring_driver', 'estimator', 'virtual_env', 'controller')


def node_factory(exe: str) -> Callable[[], Node]:
    """The node class of executable ``exe``."""
    module, cls = NODE_CLASSES[exe].split(':')
    return getattr(importlib.import_module(module), cls)


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line (ROS arguments removed)."""
    ap = argparse.ArgumentParser(prog='composed', description=__doc__.splitlines()[1])
    ap.add_argument('--nodes', default=','.join(CONTROL_NODES),
                    help='comma-separated executables to compose, of: ' + ', '.join(NODE_CLASSES))
    ap.add_argument('--no-local-bus', action='store_true',
                    help='messages between the composed nodes go through DDS too')
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.nodes.split(',') if n.strip()]
    unknown = [n for n in names if n not in NODE_CLASSES]
    if unknown or not names:
        ap.error(f"--nodes: unknown {', '.join(unknown) or '(none given)'}; "
                 f"choose from {', '.join(NODE_CLASSES)}")
    args.names = [n for n in NODE_CLASSES if n in names]  # build order
    return args


def main(args: list[str] | None = None) -> None:
    """Spin the chosen nodes in this process until SIGINT/SIGTERM."""
    argv = sys.argv if args is None else ['composed', *args]
    opts = parse_args(remove_ros_args(argv)[1:])
    run_nodes([node_factory(n) for n in opts.names], argv, local_bus=not opts.no_local_bus)
