"""
The /ethd_sim node (skeleton: joins the graph under its fixed name; no topics yet).

The algorithm it will wrap lives in this package's pure modules; the node itself comes with
the node-graph issue.
"""

from __future__ import annotations

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def main(args: list[str] | None = None) -> None:
    """Run the node until SIGINT (also during start-up: exit code 0, no traceback)."""
    node = None
    try:
        rclpy.init(args=args)
        node = Node('ethd_sim')
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
