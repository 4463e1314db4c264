"""
The five nodes in one process on one executor (``ros2 run ethd_tools composed``).

A measurement aid for the real-time benchmark: the same node classes as the five executables,
sharing one Python interpreter and one SingleThreadedExecutor (messages still go through DDS:
rclpy has no intra-process transport). Parameters come from the same params file.
"""

from __future__ import annotations

import rclpy
from rclpy.executors import ExternalShutdownException

from ethd_ros.node_main import make_executor


def main(args: list[str] | None = None) -> None:
    """Spin all five nodes in this process until SIGINT."""
    from ethd_controller.controller_node import ControllerNode
    from ethd_estimator.estimator_node import EstimatorNode
    from ethd_ring_driver.ring_driver_node import RingDriverNode
    from ethd_sim.sim_node import SimNode
    from ethd_virtual_env.virtual_env_node import VirtualEnvNode
    nodes = []
    try:
        rclpy.init(args=args)
        ex = make_executor()
        for cls in (RingDriverNode, EstimatorNode, VirtualEnvNode, ControllerNode, SimNode):
            nodes.append(cls())
            ex.add_node(nodes[-1])
        ex.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown()
