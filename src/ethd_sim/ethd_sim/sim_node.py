"""Placeholder node of ethd_sim."""

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def main(args=None) -> None:
    """Run the node until SIGINT."""
    rclpy.init(args=args)
    node = Node('ethd_sim')
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
